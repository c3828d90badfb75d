// The flocking env batched by core's VecEnv, against B FlockingEnvs stepped one by one with the
// same actions and the auto-reset seed rule written out here: env i starts with seed s + i, and
// each episode that ends takes the next seed from s + B on, in environment order within a step;
// its reward terms and info columns (the spec's, by index) come through.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/core/vec_env.hpp"
#include "spa/flocking/flocking_env.hpp"

using spa::AgentArray;
using spa::FlockingConfig;
using spa::FlockingEnv;
using spa::VecEnv;
using spa::VecEnvOutputs;

namespace {

// a VecEnv of B FlockingEnvs (the config validated by the env's constructor)
VecEnv flocking_vec(const FlockingConfig& config, int b, int threads = 1,
                    spa::AutoresetMode mode = spa::AutoresetMode::kSameStep) {
  return VecEnv(FlockingEnv(config), b, threads, mode);
}

}  // namespace

namespace {

struct Buffers {
  std::vector<double> obs, rewards, terms, force, dist, final_obs;
  std::vector<char> terminated, truncated;
  std::vector<std::int8_t> outcome;
  std::vector<std::int32_t> length;
  std::vector<std::uint64_t> seed;

  Buffers(int b, int n, int d)
      : obs(std::size_t(b) * n * d), rewards(std::size_t(b) * n),
        terms(std::size_t(b) * n * spa::kNumRewardTerms), force(std::size_t(b) * n),
        dist(std::size_t(b) * n), final_obs(std::size_t(b) * n * d), terminated(b), truncated(b),
        outcome(b), length(b), seed(b) {}

  VecEnvOutputs<double> outputs() {
    VecEnvOutputs<double> o;
    o.obs = obs.data();
    o.rewards = rewards.data();
    o.reward_terms = terms.data();
    o.info.assign(spa::kNumInfoColumns, nullptr);
    o.info[spa::kInfoForce] = force.data();
    o.info[spa::kInfoFlockDistance] = dist.data();
    o.final_obs = final_obs.data();
    o.terminated = reinterpret_cast<bool*>(terminated.data());
    o.truncated = reinterpret_cast<bool*>(truncated.data());
    o.outcome = outcome.data();
    o.length = length.data();
    o.seed = seed.data();
    return o;
  }
};

std::vector<double> random_actions(spa::Rng& rng, int b, int n, int act_dim) {
  std::vector<double> a(std::size_t(b) * n * act_dim);
  for (auto& x : a) x = rng.uniform(-1.2, 1.2);  // some out of the box: clipped alike
  return a;
}

void check_against_single_envs(int threads) {
  FlockingConfig config;
  config.num_obstacles = 6;
  const int b = 5, n = config.num_agents, d = config.observation_dim(), A = config.action_dim();
  VecEnv vec = flocking_vec(config, b, threads);
  Buffers buf(b, n, d);
  vec.reset(100, buf.outputs());

  std::vector<FlockingEnv> ref(b, FlockingEnv(config));
  std::vector<std::uint64_t> ref_seed(b);
  for (int i = 0; i < b; ++i) {
    ref_seed[i] = 100 + i;
    const AgentArray& o = ref[i].reset(ref_seed[i]);
    for (int k = 0; k < n * d; ++k) REQUIRE(buf.obs[std::size_t(i) * n * d + k] == o.data()[k]);
  }
  std::uint64_t next = 100 + b;
  spa::Rng rng(7);
  int ended = 0;
  for (int step = 0; step < 300; ++step) {
    const auto actions = random_actions(rng, b, n, A);
    vec.step(actions.data(), buf.outputs());
    for (int i = 0; i < b; ++i) {
      AgentArray a(n, A);
      std::copy(actions.begin() + i * n * A, actions.begin() + (i + 1) * n * A, a.data());
      const spa::StepResult& r = ref[i].step(a);
      REQUIRE(buf.seed[i] == ref_seed[i]);
      REQUIRE(buf.length[i] == r.t);
      REQUIRE(buf.outcome[i] == static_cast<std::int8_t>(r.outcome));
      REQUIRE(static_cast<bool>(buf.terminated[i]) == r.terminated);
      REQUIRE(static_cast<bool>(buf.truncated[i]) == r.truncated);
      for (int j = 0; j < n; ++j) {
        REQUIRE(buf.rewards[std::size_t(i) * n + j] == r.rewards[j]);
        REQUIRE(buf.force[std::size_t(i) * n + j] == r.info(j, spa::kInfoForce));
        REQUIRE(buf.dist[std::size_t(i) * n + j] == r.info(j, spa::kInfoFlockDistance));
        for (int k = 0; k < spa::kNumRewardTerms; ++k)
          REQUIRE(buf.terms[(std::size_t(i) * n + j) * spa::kNumRewardTerms + k] == r.reward_terms(j, k));
      }
      const bool done = r.terminated || r.truncated;
      for (int k = 0; k < n * d; ++k)
        REQUIRE(buf.final_obs[std::size_t(i) * n * d + k] == (done ? r.observations.data()[k] : 0.0));
      if (done) {
        ++ended;
        ref_seed[i] = next++;
        ref[i].reset(ref_seed[i]);
      }
      const AgentArray& o = ref[i].last_result().observations;
      for (int k = 0; k < n * d; ++k) REQUIRE(buf.obs[std::size_t(i) * n * d + k] == o.data()[k]);
    }
  }
  REQUIRE(ended > 5);  // the auto-reset path was exercised
  REQUIRE(vec.next_seed() == next);
}

}  // namespace

TEST_CASE("vec env: B envs step as B single envs with the auto-reset seed rule", "[vec_env]") {
  SECTION("one thread") { check_against_single_envs(1); }
  SECTION("three threads") { check_against_single_envs(3); }
}

TEST_CASE("vec env: float outputs are the double values rounded", "[vec_env]") {
  FlockingConfig config;
  VecEnv a = flocking_vec(config, 3), b = flocking_vec(config, 3);
  const int n = config.num_agents, d = config.observation_dim();
  std::vector<double> obs_d(std::size_t(3) * n * d);
  std::vector<float> obs_f(obs_d.size()), rew_f(std::size_t(3) * n);
  std::vector<double> rew_d(rew_f.size());
  VecEnvOutputs<double> od;
  od.obs = obs_d.data();
  od.rewards = rew_d.data();
  VecEnvOutputs<float> of;
  of.obs = obs_f.data();
  of.rewards = rew_f.data();
  a.reset(5, od);
  b.reset(5, of);
  spa::Rng rng(3);
  for (int step = 0; step < 50; ++step) {
    const auto actions = random_actions(rng, 3, n, config.action_dim());
    a.step(actions.data(), od);
    b.step(actions.data(), of);
    for (std::size_t k = 0; k < obs_d.size(); ++k) REQUIRE(obs_f[k] == static_cast<float>(obs_d[k]));
    for (std::size_t k = 0; k < rew_d.size(); ++k) REQUIRE(rew_f[k] == static_cast<float>(rew_d[k]));
  }
}

TEST_CASE("vec env: a non-finite action is refused before any env moves", "[vec_env]") {
  FlockingConfig config;
  const int b = 4, n = config.num_agents, d = config.observation_dim(), A = config.action_dim();
  VecEnv vec = flocking_vec(config, b, 2), ref = flocking_vec(config, b, 1);
  Buffers out(b, n, d), expect(b, n, d);
  vec.reset(0, out.outputs());
  ref.reset(0, expect.outputs());
  spa::Rng rng(1);
  auto actions = random_actions(rng, b, n, A);
  auto bad = actions;
  bad[std::size_t(3) * n * A + 2 * A + 1] = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(vec.step(bad.data(), out.outputs()),
                      Catch::Contains("actions[3, 2, 1]") && Catch::Contains("finite"));
  bad[std::size_t(3) * n * A + 2 * A + 1] = 0.0;
  bad[0] = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_AS(vec.step(bad.data(), out.outputs()), std::invalid_argument);
  // nothing moved: the same valid step gives what an untouched vec env gives
  vec.step(actions.data(), out.outputs());
  ref.step(actions.data(), expect.outputs());
  REQUIRE(out.obs == expect.obs);
  REQUIRE(out.rewards == expect.rewards);
}

TEST_CASE("vec env: bad sizes and stepping before reset are refused", "[vec_env]") {
  FlockingConfig config;
  REQUIRE_THROWS_WITH(flocking_vec(config, 0), Catch::Contains("num_envs = 0"));
  REQUIRE_THROWS_WITH(flocking_vec(config, 2, 0), Catch::Contains("threads = 0"));
  config.num_rays = 0;
  REQUIRE_THROWS_AS(flocking_vec(config, 2), std::invalid_argument);
  VecEnv vec = flocking_vec(FlockingConfig{}, 2);
  std::vector<double> actions(2 * 3 * 3, 0.0), obs(2 * 3 * 16);
  VecEnvOutputs<double> o;
  o.obs = obs.data();
  REQUIRE_THROWS_AS(vec.step(actions.data(), o), std::logic_error);
}

TEST_CASE("chunk pool: every index once, errors rethrown after all chunks", "[vec_env]") {
  spa::ChunkPool pool(3);
  std::vector<int> hits(10, 0);
  pool.run(10, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) ++hits[i];
  });
  REQUIRE(hits == std::vector<int>(10, 1));
  pool.run(2, [&](int begin, int end) {  // fewer items than threads
    for (int i = begin; i < end; ++i) ++hits[i];
  });
  REQUIRE(hits[0] == 2);
  REQUIRE(hits[1] == 2);
  REQUIRE_THROWS_WITH(pool.run(9, [&](int begin, int) {
                        if (begin > 0) throw std::runtime_error("chunk failed");
                      }),
                      "chunk failed");
  pool.run(3, [&](int, int) {});  // still usable
}

TEST_CASE("vec env: next_step returns the last observation and starts the next episode a step later",
          "[vec_env]") {
  // zero force: nobody moves, every episode times out at episode_steps; under next_step the
  // timeout step returns its own observation, and the step after it the seed s + B episode's
  FlockingConfig config;
  const int b = 2, n = config.num_agents, d = config.observation_dim(), A = config.action_dim();
  VecEnv vec = flocking_vec(config, b, 1, spa::AutoresetMode::kNextStep);
  REQUIRE(vec.autoreset_mode() == spa::AutoresetMode::kNextStep);
  Buffers buf(b, n, d);
  vec.reset(40, buf.outputs());
  std::vector<double> still(std::size_t(b) * n * A, 0.0);
  std::vector<FlockingEnv> ref(b, FlockingEnv(config));
  for (int i = 0; i < b; ++i) ref[i].reset(40 + i);
  for (int step = 0; step < config.episode_steps; ++step) {
    vec.step(still.data(), buf.outputs());
    for (int i = 0; i < b; ++i) {
      const spa::StepResult& r = ref[i].step(AgentArray::Zero(n, A));
      for (int k = 0; k < n * d; ++k) REQUIRE(buf.obs[std::size_t(i) * n * d + k] == r.observations.data()[k]);
    }
  }
  REQUIRE(static_cast<bool>(buf.truncated[0]));
  REQUIRE(buf.length[0] == config.episode_steps);
  std::vector<double> wild(still.size(), 0.9);  // ignored: the envs start their next episodes
  vec.step(wild.data(), buf.outputs());
  for (int i = 0; i < b; ++i) {
    const AgentArray& o = ref[i].reset(42 + i);
    for (int k = 0; k < n * d; ++k) REQUIRE(buf.obs[std::size_t(i) * n * d + k] == o.data()[k]);
    REQUIRE(buf.seed[i] == std::uint64_t(42 + i));
    REQUIRE(buf.length[i] == 0);
    REQUIRE_FALSE(static_cast<bool>(buf.truncated[i]));
    REQUIRE(buf.rewards[std::size_t(i) * n] == 0.0);
  }
  REQUIRE(vec.next_seed() == 44);
}
