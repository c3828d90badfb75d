// Measures the flocking env on one thread: steps/s and us/step (3 agents, observations and
// rewards included, random actions from a pre-generated table), resets/s, and core's VecEnv over
// env-steps/s at B = 1024 (auto-resets included) against one FlockingEnv stepped and reset in a
// loop, the same work without the batching; then the step against n (3 to 96 agents, every
// other agent or the 4 nearest observed) with each pair search, env.pair_search = all_pairs and
// cell_grid, on the same episodes (the two give the same bits; the ratio is the grid's saving).
// Each figure is the median of several repeats.
// Usage: env_benchmark [steps_per_repeat]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/core/vec_env.hpp"
#include "timing.hpp"

namespace {

using spa::bench::Clock;
using spa::bench::env_step_us;
using spa::bench::median;

// us per env step (resets left out) of an env under `search`, over the same episodes for every
// search: random actions from Rng(7), seeds from 0; under env.neighbours the neighbour ids are
// read after every step, as the set network's trainer does
double step_us_at(int n, int k, spa::PairSearch search, long steps, double& checksum) {
  spa::FlockingConfig c;
  c.num_agents = n;
  c.neighbours = k;
  c.pair_search = search;
  spa::FlockingEnv env(c);
  const int d = env.action_spec().dim();
  spa::Rng rng(7);
  std::vector<spa::AgentArray> table(256, spa::AgentArray(n, d));
  for (auto& a : table)
    for (int i = 0; i < n; ++i)
      for (int q = 0; q < d; ++q) a(i, q) = rng.uniform(-1.0, 1.0);
  std::vector<int> ids;
  std::vector<double> us;
  for (int rep = 0; rep < 5; ++rep) {
    std::uint64_t seed = 0;
    us.push_back(env_step_us(env, table, steps, seed, [&](const spa::StepResult& r) {
      if (k) env.observed_neighbours(ids);
      checksum += r.rewards[0];
    }));
  }
  return median(us);
}

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 2'000'000;
  constexpr int kRepeats = 7;
  constexpr int kTableSize = 4096;

  spa::FlockingEnv env;
  const int n = env.num_agents();
  const int act_dim = env.action_spec().dim();  // 3 under the default polar_vector

  // actions drawn up front so that the timed loop measures the env only
  spa::Rng rng(12345);
  std::vector<spa::AgentArray> table(kTableSize, spa::AgentArray(n, act_dim));
  for (auto& a : table)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < act_dim; ++j) a(i, j) = rng.uniform(-1.0, 1.0);

  double checksum = 0.0;
  std::vector<double> step_us;
  std::uint64_t seed = 0;
  for (int rep = 0; rep < kRepeats; ++rep)
    step_us.push_back(env_step_us(env, table, steps, seed,
                                  [&](const spa::StepResult& r) { checksum += r.rewards[0]; }));

  constexpr int kResets = 20000;
  std::vector<double> reset_us;
  for (int rep = 0; rep < kRepeats; ++rep) {
    const auto start = Clock::now();
    for (int k = 0; k < kResets; ++k) checksum += env.reset(seed++)(0, 0);
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    reset_us.push_back(seconds / kResets * 1e6);
  }

  // the vector env against the same B envs stepped one by one in a loop: the same episodes
  // (same actions, same seeds), so the ratio is what the batching itself costs or saves
  const int kB = std::getenv("VEC_B") ? std::atoi(std::getenv("VEC_B")) : 1024;
  constexpr int kBlocks = 64;  // distinct [B, n, act_dim] action blocks, so that no env drifts on a cycle
  const std::size_t block = static_cast<std::size_t>(kB) * n * act_dim;
  std::vector<double> flat(kBlocks * block);
  for (auto& x : flat) x = rng.uniform(-1.0, 1.0);
  spa::VecEnv vec(env, kB, 1);
  std::vector<float> obs(static_cast<std::size_t>(kB) * n * env.observation_spec().dim()),
      rewards(static_cast<std::size_t>(kB) * n), final_obs(obs.size());
  std::vector<char> terminated(kB), truncated(kB);
  spa::VecEnvOutputs<float> out;
  out.obs = obs.data();
  out.rewards = rewards.data();
  out.final_obs = final_obs.data();
  out.terminated = reinterpret_cast<bool*>(terminated.data());
  out.truncated = reinterpret_cast<bool*>(truncated.data());
  std::vector<spa::FlockingEnv> loop(static_cast<std::size_t>(kB), env);
  spa::AgentArray act(n, act_dim);
  const long vec_steps = std::max(1L, steps / kB);
  std::vector<double> vec_us, loop_us;
  long ended = 0;
  for (int rep = 0; rep < kRepeats; ++rep) {
    const std::uint64_t base = seed;
    seed += 1'000'000;
    vec.reset(base, out);
    auto start = Clock::now();
    for (long k = 0; k < vec_steps; ++k) {
      vec.step(flat.data() + static_cast<std::size_t>(k % kBlocks) * block, out);
      checksum += rewards[0];
    }
    vec_us.push_back(std::chrono::duration<double>(Clock::now() - start).count() /
                     static_cast<double>(vec_steps * kB) * 1e6);
    std::uint64_t next = base + static_cast<std::uint64_t>(kB);
    for (int i = 0; i < kB; ++i) loop[static_cast<std::size_t>(i)].reset(base + static_cast<std::uint64_t>(i));
    start = Clock::now();
    for (long k = 0; k < vec_steps; ++k) {
      const double* a = flat.data() + static_cast<std::size_t>(k % kBlocks) * block;
      for (int i = 0; i < kB; ++i) {
        std::copy(a + static_cast<std::size_t>(i) * n * act_dim, a + static_cast<std::size_t>(i + 1) * n * act_dim,
                  act.data());
        auto& e = loop[static_cast<std::size_t>(i)];
        const spa::StepResult& r = e.step(act);
        checksum += r.rewards[0];
        if (r.terminated || r.truncated) {
          e.reset(next++);
          ++ended;
        }
      }
    }
    loop_us.push_back(std::chrono::duration<double>(Clock::now() - start).count() /
                      static_cast<double>(vec_steps * kB) * 1e6);
  }

  const double us = median(step_us);
  const double rus = median(reset_us);
  const double vus = median(vec_us), lus = median(loop_us);
  std::printf("flocking env, %d agents, %d obstacles, one thread, median of %d repeats\n", n,
              env.config().num_obstacles, kRepeats);
  std::printf("step:  %.3f us/step  (%.0f steps/s, %ld steps per repeat)\n", us, 1e6 / us, steps);
  std::printf("reset: %.3f us/reset (%.0f resets/s)\n", rus, 1e6 / rus);
  std::printf("vec env, B = %d, float32 outputs, auto-resets included: %.3f us/env-step (%.0f env-steps/s)\n",
              kB, vus, 1e6 / vus);
  std::printf("the same %d envs stepped in a loop, same episodes:       %.3f us/env-step (%.0f env-steps/s); ratio %.2fx\n",
              kB, lus, 1e6 / lus, lus / vus);
  std::printf("episodes ended per env-step: %.4f\n",
              static_cast<double>(ended) / static_cast<double>(kRepeats * vec_steps * kB));

  std::printf("\nstep against n (us/step, resets left out; under k = 4 the neighbour ids read after "
              "each step), median of 5 repeats:\n");
  std::printf("%4s %3s %12s %12s %8s\n", "n", "k", "all_pairs", "cell_grid", "ratio");
  for (const int n_agents : {3, 6, 12, 24, 48, 96})
    for (const int k : {0, 4}) {
      const long n_steps = std::max(2000L, steps / 10 / n_agents);
      const double all = step_us_at(n_agents, k, spa::PairSearch::kAllPairs, n_steps, checksum);
      const double grid = step_us_at(n_agents, k, spa::PairSearch::kCellGrid, n_steps, checksum);
      std::printf("%4d %3d %12.3f %12.3f %7.2fx\n", n_agents, k, all, grid, all / grid);
    }
  std::printf("checksum %.6f\n", checksum);
  return 0;
}
