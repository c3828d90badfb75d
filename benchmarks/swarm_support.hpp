#pragma once
// What the scaling and swarm benchmarks share: the fit of a power law, and a replay buffer filled
// with the env's own transitions (and the neighbour ids the set critic reads). No torch.

#include <cmath>
#include <cstdint>
#include <vector>

#include "spa/flocking/flocking_env.hpp"
#include "spa/learn/replay_buffer.hpp"
#include "timing.hpp"

namespace spa::bench {

// the slope of log y against log x: the exponent k of y = c x^k
inline double fitted_exponent(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += std::log(x[i]) / x.size();
    my += std::log(y[i]) / y.size();
  }
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (std::log(x[i]) - mx) * (std::log(y[i]) - my);
    sxx += (std::log(x[i]) - mx) * (std::log(x[i]) - mx);
  }
  return sxy / sxx;
}

// transitions of the env under random actions, with the neighbour ids the set critic reads
inline void fill_played(spa::ReplayBuffer& b, spa::FlockingEnv& env, std::int64_t count, spa::Rng& rng) {
  const int n = env.num_agents(), act = env.action_spec().dim();
  spa::AgentArray a(n, act);
  std::vector<int> ids, next_ids;
  spa::AgentArray o = env.reset(0);
  env.observed_neighbours(ids);
  std::uint64_t seed = 1;
  for (std::int64_t t = 0; t < count; ++t) {
    for (Eigen::Index k = 0; k < a.size(); ++k) a.data()[k] = rng.uniform(-1, 1);
    const spa::StepResult& r = env.step(a);
    env.observed_neighbours(next_ids);
    b.add(o, a, r.rewards, r.observations, a, a, r.terminated, r.truncated, &ids, &next_ids);
    o = r.observations;
    ids = next_ids;
    if (r.terminated || r.truncated) {
      o = env.reset(seed++);
      env.observed_neighbours(ids);
    }
  }
}

/// The env's step and reset on one thread, each the median of `reps` timings: steps with random
/// actions from a table of `table` arrays (resets timed apart and left out), then `resets`
/// resets.
struct StepResetCost {
  double step_us = 0, reset_us = 0;
};
inline StepResetCost step_and_reset_us(spa::FlockingEnv& env, int table, long steps, int reps, int resets) {
  const int n = env.num_agents(), act = env.action_spec().dim();
  spa::Rng rng(7);
  std::vector<spa::AgentArray> actions(table, spa::AgentArray(n, act));
  for (auto& t : actions)
    for (Eigen::Index k = 0; k < t.size(); ++k) t.data()[k] = rng.uniform(-1, 1);
  std::vector<double> step_us, reset_us;
  std::uint64_t seed = 0;
  for (int rep = 0; rep < reps; ++rep) {
    step_us.push_back(env_step_us(env, actions, steps, seed, [](const spa::StepResult&) {}));
    const auto r0 = Clock::now();
    for (int k = 0; k < resets; ++k) env.reset(seed++);
    reset_us.push_back(std::chrono::duration<double>(Clock::now() - r0).count() / resets * 1e6);
  }
  return {median(step_us), median(reset_us)};
}

}  // namespace spa::bench
