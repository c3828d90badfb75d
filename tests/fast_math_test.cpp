#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/nn/cpu_isa.hpp"
#include "spa/nn/exact_fma.hpp"
#include "spa/nn/fast_math.hpp"

TEST_CASE("fast_tanh is within 1e-6 of std::tanh and stays in [-1, 1]") {
  std::vector<float> x;
  for (int i = -200000; i <= 200000; ++i) x.push_back(static_cast<float>(i) * 1e-4f);  // [-20, 20]
  for (float v : {0.0f, -0.0f, 1e-8f, -3e-4f, 3.9e-4f, 4.1e-4f, 7.9f, 8.0f, 50.0f, -1e30f})
    x.push_back(v);
  std::vector<float> y(x.size());
  spa::fast_tanh(x.data(), y.data(), static_cast<std::int64_t>(x.size()));
  double worst = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    worst = std::max(worst, std::abs(static_cast<double>(y[i]) - std::tanh(static_cast<double>(x[i]))));
    REQUIRE(y[i] <= 1.0f);
    REQUIRE(y[i] >= -1.0f);
  }
  CHECK(worst < 1e-6);
  // odd, and exact where tanh(x) = x in float
  CHECK(y[200000] == 0.0f);
  float tiny = 1e-8f, out = 0.0f;
  spa::fast_tanh(&tiny, &out, 1);
  CHECK(out == tiny);
  INFO("kernels: " << spa::cpu_isa_name(spa::cpu_isa()));
}

TEST_CASE("fast_tanh works in place and propagates NaN") {
  std::vector<float> v = {0.5f, std::numeric_limits<float>::quiet_NaN(), -2.0f};
  spa::fast_tanh(v.data(), v.data(), 3);
  CHECK(v[0] == Approx(std::tanh(0.5)).margin(1e-6));
  CHECK(std::isnan(v[1]));
  CHECK(v[2] == Approx(std::tanh(-2.0)).margin(1e-6));
}

TEST_CASE("fast_tanh_backward is grad * (1 - y^2)") {
  // 2 * (1 - 0.25) = 1.5; -1 * (1 - 0) = -1; 3 * (1 - 1) = 0
  const float grad[3] = {2.0f, -1.0f, 3.0f}, y[3] = {0.5f, 0.0f, -1.0f};
  float out[3];
  spa::fast_tanh_backward(grad, y, out, 3);
  CHECK(out[0] == 1.5f);
  CHECK(out[1] == -1.0f);
  CHECK(out[2] == 0.0f);
}

TEST_CASE("fast_tanh: every build gives the baseline's bits", "[fast_math]") {
  // inputs: a sweep of [-10, 10] by 2^-16 (both sides of the clamp at 7.905 and of the tiny
  // cut at 4e-4), random bit patterns of every exponent, and the special values
  std::vector<float> x;
  for (int i = -10 * 65536; i <= 10 * 65536; ++i) x.push_back(static_cast<float>(i) / 65536.0f);
  spa::Rng rng(5);
  for (int i = 0; i < 1000000; ++i) {
    const auto bits = static_cast<std::uint32_t>(rng.uniform(0.0, 4294967296.0));
    float v;
    std::memcpy(&v, &bits, sizeof v);
    x.push_back(v);
  }
  for (float v : {0.0f, -0.0f, 7.90531110763549805f, -7.90531110763549805f, 4e-4f, -4e-4f,
                  std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                  std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max()})
    x.push_back(v);
  const auto n = static_cast<std::int64_t>(x.size());
  // the backward pass on tanh outputs, with gradients of every sign and size
  std::vector<float> want(x.size()), grad(x.size()), want_back(x.size());
  spa::detail::fast_tanh_baseline(x.data(), want.data(), n);
  for (auto& g : grad) g = static_cast<float>(rng.uniform(-4.0, 4.0));
  spa::detail::fast_tanh_backward_baseline(grad.data(), want.data(), want_back.data(), n);
  struct Build {
    std::string name;
    spa::CpuIsa isa;
    void (*tanh)(const float*, float*, std::int64_t);
    void (*backward)(const float*, const float*, float*, std::int64_t);
  };
  const Build builds[] = {
      {"avx2", spa::CpuIsa::kAvx2, spa::detail::fast_tanh_avx2, spa::detail::fast_tanh_backward_avx2},
      {"avx512", spa::CpuIsa::kAvx512, spa::detail::fast_tanh_avx512,
       spa::detail::fast_tanh_backward_avx512}};
  int compared = 0;
  for (const auto& b : builds) {
    if (!spa::cpu_has(b.isa)) continue;
    ++compared;
    std::vector<float> got(x.size()), got_back(x.size());
    b.tanh(x.data(), got.data(), n);
    b.backward(grad.data(), want.data(), got_back.data(), n);
    // a NaN stays a NaN (its payload is not part of the contract)
    std::size_t differ = 0, first = x.size();
    for (std::size_t i = 0; i < x.size(); ++i) {
      const bool same = std::isnan(want[i])
                            ? std::isnan(got[i])
                            : std::memcmp(&got[i], &want[i], sizeof(float)) == 0 &&
                                  std::memcmp(&got_back[i], &want_back[i], sizeof(float)) == 0;
      if (same) continue;
      ++differ;
      first = std::min(first, i);
    }
    INFO(b.name << ": " << differ << " of " << x.size() << " differ, the first at x = "
                << (first < x.size() ? x[first] : 0.0f));
    REQUIRE(differ == 0);
    // odd lengths: the vector builds' scalar tails agree too
    for (std::int64_t len : {1, 3, 7, 9, 15, 17, 33}) {
      std::vector<float> part(static_cast<std::size_t>(len));
      b.tanh(x.data() + 12345, part.data(), len);
      for (std::int64_t i = 0; i < len; ++i)
        REQUIRE((std::isnan(part[i]) ? std::isnan(want[12345 + i])
                                     : std::memcmp(&part[i], &want[12345 + i], sizeof(float)) == 0));
    }
  }
  INFO("vector builds compared with the baseline: " << compared);
  CHECK(compared == spa::cpu_has(spa::CpuIsa::kAvx2) + spa::cpu_has(spa::CpuIsa::kAvx512));
}

TEST_CASE("exact_fma: the baseline's emulation rounds once, as the FMA instruction", "[fast_math]") {
  // std::fma is the instruction where this file targets one (AArch64), glibc's correctly rounded
  // fmaf elsewhere (this file is built without -mfma on x86); the emulation is what the baseline
  // x86-64 kernels run
  auto same = [](float a, float b, float c) {
    const float want = std::fma(a, b, c), got = spa::exact_fma_emulated(a, b, c);
    return std::isnan(want) ? std::isnan(got) : std::memcmp(&want, &got, sizeof want) == 0;
  };
  spa::Rng rng(8);
  auto random_float = [&rng] {
    const auto bits = static_cast<std::uint32_t>(rng.uniform(0.0, 4294967296.0));
    float v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  };
  // any bit patterns: every exponent, subnormals, infinities, NaN
  int differ = 0;
  for (int k = 0; k < 300000; ++k) differ += !same(random_float(), random_float(), random_float());
  // products near c's size, where the sum cancels or rounds
  for (int k = 0; k < 300000; ++k) {
    const float a = static_cast<float>(rng.uniform(-2.0, 2.0)), b = static_cast<float>(rng.uniform(-2.0, 2.0));
    differ += !same(a, b, static_cast<float>(rng.uniform(-4.0, 4.0)));
    differ += !same(a, b, -a * b);
  }
  REQUIRE(differ == 0);
  // the double-rounding trap: c = 2^e (1 + 2^-23) has an odd last bit, and a b is the half ulp
  // of c less r^2 2^(e-70), which no double holds: rounded to a double the sum is the midpoint,
  // which would round up to even; the fma rounds down to c
  for (int e = -80; e <= 100; e += 7) {
    for (int r = 1; r <= 300; r += 13) {
      for (float sign : {1.0f, -1.0f}) {
        const float c = sign * std::ldexp(1.0f + std::ldexp(1.0f, -23), e);
        const float a = std::ldexp(1.0f + static_cast<float>(r) * std::ldexp(1.0f, -23), e - 24 - 20);
        const float b = sign * std::ldexp(1.0f - static_cast<float>(r) * std::ldexp(1.0f, -23), 20);
        INFO("c = " << c << ", a = " << a << ", b = " << b);
        REQUIRE(static_cast<float>(static_cast<double>(a) * b + c) != std::fma(a, b, c));
        REQUIRE(same(a, b, c));
      }
    }
  }
  for (float z : {0.0f, -0.0f})
    for (float w : {0.0f, -0.0f, 1.0f}) REQUIRE(same(z, w, z));
  const float inf = std::numeric_limits<float>::infinity();
  REQUIRE(same(inf, 1.0f, -1.0f));
  REQUIRE(same(std::numeric_limits<float>::max(), 2.0f, -std::numeric_limits<float>::max()));
}
