#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "spa/core/rng.hpp"

using spa::Rng;

TEST_CASE("mix64 matches the splitmix64 reference values") {
  // splitmix64 with state 0 yields 0xE220A8397B1DCDAF as its first output (Vigna's reference)
  CHECK(spa::mix64(0) == 0xE220A8397B1DCDAFULL);
}

TEST_CASE("xoshiro256** matches the reference sequence for a known state") {
  // reference: state {1, 2, 3, 4} -> first outputs 11520, 0, 1509978240, 1215971899390074240
  Rng rng;
  rng.set_state({1, 2, 3, 4});
  CHECK(rng.next_u64() == 11520ULL);
  CHECK(rng.next_u64() == 0ULL);
  CHECK(rng.next_u64() == 1509978240ULL);
  CHECK(rng.next_u64() == 1215971899390074240ULL);
}

TEST_CASE("a seed fixes the sequence and the state round-trips") {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 10; ++i) {
    const auto x = a.next_u64();
    CHECK(x == b.next_u64());
    CHECK(x != c.next_u64());
  }
  Rng d;
  d.set_state(a.state());
  CHECK(d.uniform() == a.uniform());
}

TEST_CASE("uniform, below and normal have the right ranges and moments") {
  Rng rng(7);
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform(2.0, 5.0);
    REQUIRE(u >= 2.0);
    REQUIRE(u < 5.0);
    sum += u;
  }
  CHECK(sum / n == Approx(3.5).epsilon(0.01));
  std::set<std::uint64_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const auto k = rng.below(4);
    REQUIRE(k < 4);
    seen.insert(k);
  }
  CHECK(seen.size() == 4);
  sum = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.normal();
    REQUIRE(std::isfinite(z));
    sum += z;
    sq += z * z;
  }
  CHECK(sum / n == Approx(0.0).margin(0.01));
  CHECK(sq / n == Approx(1.0).epsilon(0.02));
}
