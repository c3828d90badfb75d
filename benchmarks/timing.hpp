#pragma once
// Timing helpers shared by the benchmarks: medians of repeated measurements.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

namespace spa::bench {

using Clock = std::chrono::steady_clock;

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Median wall time of f() over `reps` calls, in microseconds, after a warm-up of
/// max(20, reps / 10) calls.
template <class F>
double median_us(int reps, F&& f) {
  for (int k = 0; k < std::max(20, reps / 10); ++k) f();
  std::vector<double> t;
  t.reserve(reps);
  for (int k = 0; k < reps; ++k) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  return median(t);
}

/// One timed run of an env: reset from `seed`, then `steps` steps with the actions of `table`
/// in turn, each episode's end reset from the next seed; after_step(result) runs after every
/// step, inside the timing. Resets are timed apart and left out, so that the figure is the step
/// alone. Returns microseconds per step; `seed` is left after the last seed used.
template <class Env, class Table, class AfterStep>
double env_step_us(Env& env, const Table& table, long steps, std::uint64_t& seed,
                   AfterStep&& after_step) {
  env.reset(seed++);
  double reset_s = 0.0;
  const auto t0 = Clock::now();
  for (long k = 0; k < steps; ++k) {
    const auto& r = env.step(table[static_cast<std::size_t>(k) % table.size()]);
    after_step(r);
    if (r.terminated || r.truncated) {
      const auto r0 = Clock::now();
      env.reset(seed++);
      reset_s += std::chrono::duration<double>(Clock::now() - r0).count();
    }
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  return (s - reset_s) / static_cast<double>(steps) * 1e6;
}

}  // namespace spa::bench
