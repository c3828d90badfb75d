#pragma once
// A small, portable, serialisable random number generator (xoshiro256**, seeded by splitmix64).
// Own conversions to uniform and normal numbers so that a seed gives the same numbers on every
// standard library, and the whole state is four integers (checkpoints store it as is).

#include <array>
#include <cstdint>

namespace spa {

/// splitmix64 finaliser: a bijective mix of a 64-bit value.
std::uint64_t mix64(std::uint64_t x);

class Rng {
 public:
  using State = std::array<std::uint64_t, 4>;

  explicit Rng(std::uint64_t seed = 0) { seed_with(seed); }
  void seed_with(std::uint64_t seed);

  std::uint64_t next_u64();
  /// Uniform in [0, 1), 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0 (Lemire's method without bias).
  std::uint64_t below(std::uint64_t n);
  /// Standard normal (Box-Muller, one value per two uniforms, no cached spare).
  double normal();

  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }

 private:
  State s_{};
};

}  // namespace spa
