// Measures the flocking env on one thread: steps/s and us/step (3 agents, observations and
// rewards included, random actions from a pre-generated table), and resets/s.
// Each figure is the median of several repeats. Usage: env_benchmark [steps_per_repeat]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/rng.hpp"
#include "flocking/flocking_env.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 2'000'000;
  constexpr int kRepeats = 7;
  constexpr int kTableSize = 4096;

  spa::FlockingEnv env;
  const int n = env.num_agents();

  // actions drawn up front so that the timed loop measures the env only
  spa::Rng rng(12345);
  std::vector<spa::AgentArray> table(kTableSize, spa::AgentArray(n, 2));
  for (auto& a : table)
    for (int i = 0; i < n; ++i) a.row(i) << rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0);

  double checksum = 0.0;
  std::vector<double> step_us;
  std::uint64_t seed = 0;
  for (int rep = 0; rep < kRepeats; ++rep) {
    long done = 0, resets_in_loop = 0;
    env.reset(seed++);
    double reset_seconds = 0.0;
    const auto start = Clock::now();
    while (done < steps) {
      const spa::StepResult& r = env.step(table[done % kTableSize]);
      checksum += r.rewards[0];
      ++done;
      if (r.terminated || r.truncated) {
        // resets are timed separately and subtracted, so that the figure is the step alone
        const auto r0 = Clock::now();
        env.reset(seed++);
        reset_seconds += std::chrono::duration<double>(Clock::now() - r0).count();
        ++resets_in_loop;
      }
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    step_us.push_back((seconds - reset_seconds) / static_cast<double>(done) * 1e6);
  }

  constexpr int kResets = 20000;
  std::vector<double> reset_us;
  for (int rep = 0; rep < kRepeats; ++rep) {
    const auto start = Clock::now();
    for (int k = 0; k < kResets; ++k) checksum += env.reset(seed++)(0, 0);
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    reset_us.push_back(seconds / kResets * 1e6);
  }

  const double us = median(step_us);
  const double rus = median(reset_us);
  std::printf("flocking env, %d agents, %d obstacles, one thread, median of %d repeats\n", n,
              env.config().num_obstacles, kRepeats);
  std::printf("step:  %.3f us/step  (%.0f steps/s, %ld steps per repeat)\n", us, 1e6 / us, steps);
  std::printf("reset: %.3f us/reset (%.0f resets/s)\n", rus, 1e6 / rus);
  std::printf("checksum %.6f\n", checksum);
  return 0;
}
