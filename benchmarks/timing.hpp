#pragma once
// Timing helpers shared by the benchmarks: medians of repeated measurements.

#include <algorithm>
#include <chrono>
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

}  // namespace spa::bench
