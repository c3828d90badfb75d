// End to end: the trainer and the learners together must learn. Every other learner test checks
// one update against a reference; a bug shared by the fast update and its reference, or in the
// trainer (the noisy action stored, mu(o) aligned with o, the warm-up, the update period), would
// pass them all and still not learn. Here MADDPG and SPA-MARL train on the stand-in task (agents
// steer to a target on the unit square) with the paper's hyper-parameters, from two seeds each,
// and must reach a stated success rate within a stated budget.

#include <catch2/catch.hpp>

#include <cstdio>

#include "spa/core/evaluator.hpp"
#include "spa/learn/trainer.hpp"
#include "learn_test_support.hpp"

namespace fs = std::filesystem;

namespace {

struct Learned {
  double success = 0.0;       // over 200 evaluation episodes, after training
  double success_before = 0.0;
  double reward = 0.0, reward_before = 0.0;
};

Learned train_and_evaluate(const std::string& algo, std::uint64_t seed, std::int64_t episodes,
                           int agents, double arrival) {
  spa::test::PointFlockEnv env(agents, 20, arrival);
  spa::test::SteerToTarget mu;
  spa::LearnerConfig lc;
  spa::apply_algo_preset(algo, lc);
  lc.buffer_capacity = 50000;
  lc.angle_component = 1;  // the stand-in env's actions are (thrust, angle)
  spa::TrainConfig tc;
  tc.episodes = episodes;
  tc.seed = seed;
  tc.eval_every = 0;
  tc.save_every = 0;
  const auto dir = fs::temp_directory_path() / ("spa_learning_test_" + algo + std::to_string(seed));
  fs::remove_all(dir);
  fs::create_directories(dir);
  spa::Trainer trainer(lc, tc, env, mu, dir);
  spa::EvalConfig ec;
  ec.episodes = 200;
  ec.seed_base = 1000000000ULL;
  Learned out;
  const auto before = spa::evaluate(env, *trainer.policy(), ec).metrics;
  trainer.run();
  const auto after = spa::evaluate(env, *trainer.policy(), ec).metrics;
  out.success_before = before.at("success_rate").mean;
  out.success = after.at("success_rate").mean;
  out.reward_before = before.at("reward").mean;
  out.reward = after.at("reward").mean;
  std::printf("learning_test: %s seed %llu, %d agent(s), %lld episodes: success %.3f, reward %.3f "
              "(before: %.3f, %.3f)\n",
              algo.c_str(), static_cast<unsigned long long>(seed), agents,
              static_cast<long long>(episodes), out.success, out.reward, out.success_before,
              out.reward_before);
  fs::remove_all(dir);
  return out;
}

}  // namespace

// Measured on this code with the default learner configuration (2 seeds each, 1 500 episodes of
// at most 20 steps, about 0.7 s a run): 1 agent, arrival within 0.08: MADDPG success 0.435 /
// 0.570, SPA-MARL 0.925 / 0.790, from 0.15-0.16 untrained; 2 agents, both within 0.15: reward
// -2.2 -> -0.2 (MADDPG), -2.2 -> -1.0 / -2.1 -> -0.4 (SPA-MARL). The bars below leave room for
// float-level differences between builds, which a chaotic training loop amplifies; a learner that
// does not learn (no updates, a broken target or gradient) stays far below them.
TEST_CASE("learning: MADDPG and SPA-MARL learn the stand-in task", "[learning]") {
  for (std::uint64_t seed : {1, 2}) {
    INFO("seed " << seed);
    const Learned maddpg = train_and_evaluate("maddpg", seed, 1500, 1, 0.08);
    const Learned spa = train_and_evaluate("spa-marl", seed, 1500, 1, 0.08);
    CHECK(maddpg.success_before <= 0.2);
    CHECK(maddpg.success >= 0.3);
    CHECK(spa.success >= 0.6);
    // several agents: each its own critic over every agent's observation and action
    for (const char* algo : {"maddpg", "spa-marl"}) {
      INFO(algo << ", 2 agents");
      const Learned two = train_and_evaluate(algo, seed, 1500, 2, 0.15);
      CHECK(two.reward >= two.reward_before + 0.75);
    }
  }
}
