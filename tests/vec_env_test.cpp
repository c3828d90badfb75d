// VecEnv over a counting env whose every number is written out here: the seed rule, the three
// autoreset modes step by step, masked resets, thread independence and the refusals.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "spa/core/vec_env.hpp"

using spa::AgentArray;
using spa::AutoresetMode;
using spa::VecEnv;
using spa::VecEnvOutputs;

namespace {

// The episode of seed s lasts 2 + s % 3 steps and then terminates (s even) or truncates (s odd)
// with outcome 1. Agent a observes (s, t, a); it earns its action + t; its one reward term is its
// action, its one info column t.
class CountingEnv final : public spa::MultiAgentEnv {
 public:
  CountingEnv() {
    obs_spec_.low = {0, 0, 0};
    obs_spec_.high = {1e9, 10, 1};
    act_spec_.low = {-1};
    act_spec_.high = {1};
    spec_.outcomes = {"running", "ended"};
    spec_.reward_terms = {"action"};
    spec_.info = {{"t", spa::InfoSpec::Reduce::kMeanOverAgentSteps}};
    spec_.metrics = {{"return", spa::MetricSpec::Of::kReturn, 0}};
    spec_.validate();
  }
  int num_agents() const override { return 2; }
  const spa::BoxSpec& observation_spec() const override { return obs_spec_; }
  const spa::BoxSpec& action_spec() const override { return act_spec_; }
  int max_episode_steps() const override { return 4; }
  const spa::EpisodeSpec& episode_spec() const override { return spec_; }
  const AgentArray& reset(std::uint64_t seed) override {
    seed_ = seed;
    r_ = spa::StepResult{};
    observe();
    return r_.observations;
  }
  const spa::StepResult& step(const AgentArray& actions) override {
    if (r_.outcome != 0) throw std::logic_error("step() after the episode ended");
    r_.t += 1;
    r_.rewards.resize(2);
    r_.reward_terms.resize(2, 1);
    r_.info.resize(2, 1);
    for (int a = 0; a < 2; ++a) {
      r_.rewards[a] = actions(a, 0) + r_.t;
      r_.reward_terms(a, 0) = actions(a, 0);
      r_.info(a, 0) = r_.t;
    }
    if (r_.t == length(seed_)) {
      r_.outcome = 1;
      r_.terminated = seed_ % 2 == 0;
      r_.truncated = !r_.terminated;
    }
    observe();
    return r_;
  }
  std::unique_ptr<spa::MultiAgentEnv> clone() const override { return std::make_unique<CountingEnv>(*this); }

  static int length(std::uint64_t seed) { return 2 + static_cast<int>(seed % 3); }

 private:
  void observe() {
    r_.observations.resize(2, 3);
    for (int a = 0; a < 2; ++a) r_.observations.row(a) << static_cast<double>(seed_), r_.t, a;
  }

  spa::BoxSpec obs_spec_, act_spec_;
  spa::EpisodeSpec spec_;
  std::uint64_t seed_ = 0;
  spa::StepResult r_;
};

struct Buffers {
  std::vector<double> obs, final_obs, rewards, terms, t;
  std::vector<char> terminated, truncated;
  std::vector<std::int8_t> outcome;
  std::vector<std::int32_t> length;
  std::vector<std::uint64_t> seed;

  explicit Buffers(int b)
      : obs(std::size_t(b) * 6, -1.0), final_obs(std::size_t(b) * 6, -1.0), rewards(std::size_t(b) * 2),
        terms(std::size_t(b) * 2), t(std::size_t(b) * 2), terminated(b), truncated(b), outcome(b), length(b),
        seed(b) {}

  VecEnvOutputs<double> outputs() {
    VecEnvOutputs<double> o;
    o.obs = obs.data();
    o.final_obs = final_obs.data();
    o.rewards = rewards.data();
    o.reward_terms = terms.data();
    o.info = {t.data()};
    o.terminated = reinterpret_cast<bool*>(terminated.data());
    o.truncated = reinterpret_cast<bool*>(truncated.data());
    o.outcome = outcome.data();
    o.length = length.data();
    o.seed = seed.data();
    return o;
  }
  /// env i's observation of agent a: (seed, t, a)
  std::vector<double> obs_of(int i, int a) const {
    const auto at = obs.begin() + (i * 2 + a) * 3;
    return {at, at + 3};
  }
  std::vector<double> final_obs_of(int i, int a) const {
    const auto at = final_obs.begin() + (i * 2 + a) * 3;
    return {at, at + 3};
  }
};

using Obs = std::vector<double>;

std::vector<double> constant_actions(int b, double value) { return std::vector<double>(std::size_t(b) * 2, value); }

}  // namespace

TEST_CASE("vec env: same_step resets an ended env within its step, seeds in env order", "[vec_env]") {
  // seeds 10, 11, 12: lengths 3, 4, 2; 10 and 12 terminate, 11 truncates
  VecEnv vec(CountingEnv{}, 3, 1, AutoresetMode::kSameStep);
  REQUIRE(vec.autoreset_mode() == AutoresetMode::kSameStep);
  Buffers out(3);
  vec.reset(10, out.outputs());
  REQUIRE(out.seed == std::vector<std::uint64_t>{10, 11, 12});
  REQUIRE(out.obs_of(2, 1) == Obs{12, 0, 1});
  REQUIRE(vec.next_seed() == 13);

  const auto half = constant_actions(3, 0.5);
  vec.step(half.data(), out.outputs());  // t = 1 everywhere
  REQUIRE(out.rewards == std::vector<double>(6, 1.5));
  REQUIRE(out.terms == std::vector<double>(6, 0.5));
  REQUIRE(out.t == std::vector<double>(6, 1.0));
  REQUIRE(out.final_obs == std::vector<double>(18, 0.0));

  vec.step(half.data(), out.outputs());  // t = 2: env 2 (seed 12) terminates and takes seed 13
  REQUIRE(out.terminated[2]);
  REQUIRE_FALSE(out.truncated[2]);
  REQUIRE(out.outcome[2] == 1);
  REQUIRE(out.length[2] == 2);
  REQUIRE(out.seed[2] == 12);  // the step's episode, not the new one
  REQUIRE(out.final_obs_of(2, 0) == Obs{12, 2, 0});
  REQUIRE(out.obs_of(2, 0) == Obs{13, 0, 0});
  REQUIRE(out.final_obs_of(0, 0) == Obs{0, 0, 0});
  REQUIRE(out.obs_of(0, 0) == Obs{10, 2, 0});
  REQUIRE_FALSE(vec.ended(2));

  vec.step(half.data(), out.outputs());  // t = 3: env 0 (seed 10) terminates, takes seed 14
  REQUIRE(out.terminated[0]);
  REQUIRE(out.obs_of(0, 1) == Obs{14, 0, 1});
  REQUIRE(out.seed[2] == 13);
  REQUIRE(out.obs_of(2, 1) == Obs{13, 1, 1});
  REQUIRE(vec.next_seed() == 15);
}

TEST_CASE("vec env: next_step starts an ended env at the next step, which ignores its action", "[vec_env]") {
  VecEnv vec(CountingEnv{}, 3, 1, AutoresetMode::kNextStep);
  Buffers out(3);
  vec.reset(10, out.outputs());
  const auto half = constant_actions(3, 0.5);
  vec.step(half.data(), out.outputs());
  vec.step(half.data(), out.outputs());  // env 2 terminates: its last observation is returned
  REQUIRE(out.terminated[2]);
  REQUIRE(out.rewards[4] == 2.5);
  REQUIRE(out.obs_of(2, 0) == Obs{12, 2, 0});
  REQUIRE(out.final_obs_of(2, 0) == Obs{-1, -1, -1});  // left alone outside same_step
  REQUIRE(vec.ended(2));
  REQUIRE(vec.next_seed() == 13);

  auto actions = constant_actions(3, 0.25);
  actions[4] = actions[5] = std::numeric_limits<double>::max();  // env 2's: ignored
  vec.step(actions.data(), out.outputs());  // env 2 starts seed 13; env 0 (seed 10) terminates at t = 3
  REQUIRE(out.obs_of(2, 1) == Obs{13, 0, 1});
  REQUIRE(out.rewards[4] == 0.0);
  REQUIRE(out.rewards[5] == 0.0);
  REQUIRE(out.terms[4] == 0.0);
  REQUIRE(out.t[5] == 0.0);
  REQUIRE_FALSE(out.terminated[2]);
  REQUIRE_FALSE(out.truncated[2]);
  REQUIRE(out.outcome[2] == 0);
  REQUIRE(out.length[2] == 0);
  REQUIRE(out.seed[2] == 13);
  REQUIRE_FALSE(vec.ended(2));
  REQUIRE(out.terminated[0]);
  REQUIRE(out.rewards[0] == 3.25);
  REQUIRE(out.obs_of(0, 0) == Obs{10, 3, 0});
  REQUIRE(vec.ended(0));

  vec.step(half.data(), out.outputs());  // env 0 starts seed 14: the same seed same_step gives it
  REQUIRE(out.obs_of(0, 0) == Obs{14, 0, 0});
  REQUIRE(out.seed[0] == 14);
  REQUIRE(out.obs_of(2, 0) == Obs{13, 1, 0});
  REQUIRE(out.rewards[4] == 1.5);
}

TEST_CASE("vec env: disabled refuses to step an ended env; a masked reset starts it", "[vec_env]") {
  VecEnv vec(CountingEnv{}, 3, 2, AutoresetMode::kDisabled);
  Buffers out(3);
  const bool all[3] = {true, true, true};
  REQUIRE_THROWS_WITH(vec.reset(all, std::nullopt, out.outputs()), Catch::Contains("first reset()"));
  vec.reset(10, out.outputs());
  const auto half = constant_actions(3, 0.5);
  vec.step(half.data(), out.outputs());
  vec.step(half.data(), out.outputs());  // env 2 ended
  REQUIRE(vec.ended(2));
  REQUIRE_THROWS_AS(vec.step(half.data(), out.outputs()), std::logic_error);
  REQUIRE_THROWS_WITH(vec.step(half.data(), out.outputs()), Catch::Contains("envs 2"));
  REQUIRE(out.obs_of(0, 0) == Obs{10, 2, 0});  // nothing moved

  const bool none[3] = {false, false, false};
  REQUIRE_THROWS_AS(vec.reset(none, std::nullopt, out.outputs()), std::invalid_argument);
  const bool only_2[3] = {false, false, true};
  vec.reset(only_2, std::nullopt, out.outputs());  // the counter's next seed
  REQUIRE(out.seed == std::vector<std::uint64_t>{10, 11, 13});
  REQUIRE(out.obs_of(2, 0) == Obs{13, 0, 0});
  REQUIRE(out.obs_of(0, 1) == Obs{10, 2, 1});  // the others keep their episodes
  REQUIRE_FALSE(vec.ended(2));
  REQUIRE(vec.next_seed() == 14);

  vec.step(half.data(), out.outputs());  // env 0 ends (t = 3)
  const bool first_two[3] = {true, true, false};
  vec.reset(first_two, std::uint64_t{100}, out.outputs());  // a seed: env i takes 100 + i
  REQUIRE(out.seed == std::vector<std::uint64_t>{100, 101, 13});
  REQUIRE(out.obs_of(1, 0) == Obs{101, 0, 0});
  REQUIRE(out.obs_of(2, 0) == Obs{13, 1, 0});
  REQUIRE(vec.next_seed() == 103);
}

TEST_CASE("vec env: every mode gives the same numbers on one thread and on three", "[vec_env]") {
  for (const auto mode : {AutoresetMode::kSameStep, AutoresetMode::kNextStep, AutoresetMode::kDisabled}) {
    VecEnv one(CountingEnv{}, 7, 1, mode), three(CountingEnv{}, 7, 3, mode);
    Buffers a(7), b(7);
    one.reset(5, a.outputs());
    three.reset(5, b.outputs());
    for (int step = 0; step < 12; ++step) {
      bool m[7], any = false;
      for (int i = 0; i < 7; ++i) {
        m[i] = one.ended(i);
        any = any || m[i];
      }
      if (mode == AutoresetMode::kDisabled && any) {
        one.reset(m, std::nullopt, a.outputs());
        three.reset(m, std::nullopt, b.outputs());
      }
      const auto actions = constant_actions(7, 0.1 * step - 0.5);
      one.step(actions.data(), a.outputs());
      three.step(actions.data(), b.outputs());
      REQUIRE(a.obs == b.obs);
      REQUIRE(a.rewards == b.rewards);
      REQUIRE(a.seed == b.seed);
      REQUIRE(a.terminated == b.terminated);
    }
    REQUIRE(one.next_seed() == three.next_seed());
    REQUIRE(one.next_seed() > 12);  // episodes ended and new ones started
  }
}

TEST_CASE("vec env: refusals", "[vec_env]") {
  REQUIRE_THROWS_WITH(VecEnv(CountingEnv{}, 0), Catch::Contains("num_envs = 0"));
  REQUIRE_THROWS_WITH(VecEnv(CountingEnv{}, 2, 0), Catch::Contains("threads = 0"));
  VecEnv vec(CountingEnv{}, 2);
  Buffers out(2);
  const auto half = constant_actions(2, 0.5);
  REQUIRE_THROWS_AS(vec.step(half.data(), out.outputs()), std::logic_error);
  vec.reset(0, out.outputs());
  auto bad = half;
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(vec.step(bad.data(), out.outputs()), Catch::Contains("actions[1, 1, 0]"));
  vec.step(half.data(), out.outputs());
  REQUIRE(out.obs_of(1, 0) == Obs{1, 1, 0});  // the refused step moved nothing
  REQUIRE(spa::autoreset_mode_from_name("next_step") == AutoresetMode::kNextStep);
  REQUIRE(std::string(spa::autoreset_mode_name(AutoresetMode::kDisabled)) == "disabled");
  REQUIRE_THROWS_WITH(spa::autoreset_mode_from_name("NextStep"),
                      Catch::Contains("'NextStep'") && Catch::Contains("same_step, next_step or disabled"));
}

TEST_CASE("vec env: replay puts an env back mid-episode; observe writes the current observations", "[vec_env]") {
  // an on-policy trainer's resume: env 0 replayed 2 steps into seed 11's episode (3 steps long),
  // env 1 at the start of seed 12's; then the same steps as an env that never stopped
  VecEnv straight(CountingEnv(), 2), resumed(CountingEnv(), 2);
  Buffers a(2), b(2);
  straight.reset(11, a.outputs());
  straight.step(constant_actions(2, 0.5).data(), a.outputs());
  straight.step(constant_actions(2, 0.5).data(), a.outputs());  // env 1 (seed 12, 2 steps) restarts as 13
  resumed.replay(0, 11, std::vector<double>(4, 0.5));
  resumed.replay(1, 13, {});
  resumed.set_next_seed(straight.next_seed());
  resumed.observe(b.outputs());
  CHECK(resumed.episode_seed(0) == 11);
  CHECK(b.obs == a.obs);
  straight.step(constant_actions(2, -0.5).data(), a.outputs());
  resumed.step(constant_actions(2, -0.5).data(), b.outputs());
  CHECK(b.obs == a.obs);
  CHECK(b.seed == a.seed);
  CHECK(b.rewards == a.rewards);
  CHECK(resumed.next_seed() == straight.next_seed());
  // a replay that would end the episode, or the wrong number of values, is refused
  CHECK_THROWS_WITH(resumed.replay(0, 11, std::vector<double>(8, 0.5)), Catch::Contains("ends at step 4"));
  CHECK_THROWS_AS(resumed.replay(0, 11, std::vector<double>(3, 0.5)), std::invalid_argument);
}

namespace {

// two agents that see each other as one neighbour record: agent 0's record holds agent 1 on odd
// steps only (padding, id -1, on even ones)
class NeighbourEnv final : public spa::MultiAgentEnv {
 public:
  NeighbourEnv() {
    obs_.low = {0, 0};
    obs_.high = {1, 1};
    obs_.slices = {{"others", 0, 2, 1}};
    act_.low = {-1};
    act_.high = {1};
    spec_.outcomes = {"running", "ended"};
    spec_.metrics = {{"return", spa::MetricSpec::Of::kReturn, 0}};
  }
  int num_agents() const override { return 2; }
  const spa::BoxSpec& observation_spec() const override { return obs_; }
  const spa::BoxSpec& action_spec() const override { return act_; }
  int max_episode_steps() const override { return 3; }
  const spa::EpisodeSpec& episode_spec() const override { return spec_; }
  const AgentArray& reset(std::uint64_t) override {
    r_ = spa::StepResult{};
    r_.observations = AgentArray::Zero(2, 2);
    return r_.observations;
  }
  const spa::StepResult& step(const AgentArray&) override {
    r_.t += 1;
    r_.rewards = Eigen::ArrayXd::Zero(2);
    r_.truncated = r_.t == 3;
    r_.outcome = r_.truncated ? 1 : 0;
    return r_;
  }
  void observed_neighbours(std::vector<int>& ids) const override {
    ids = {r_.t % 2 == 1 ? 1 : -1, 0};
  }
  std::unique_ptr<spa::MultiAgentEnv> clone() const override { return std::make_unique<NeighbourEnv>(*this); }

 private:
  spa::BoxSpec obs_, act_;
  spa::EpisodeSpec spec_;
  spa::StepResult r_;
};

}  // namespace

TEST_CASE("vec env: the neighbour ids of the observations, and of an episode's last one", "[vec_env]") {
  VecEnv vec(NeighbourEnv(), 1);
  CHECK(vec.neighbour_records() == 1);
  std::vector<double> obs(4), final_obs(4);
  std::vector<std::int32_t> ids(2, 7), final_ids(2, 7);
  VecEnvOutputs<double> out;
  out.obs = obs.data();
  out.final_obs = final_obs.data();
  out.neighbour_ids = ids.data();
  out.final_neighbour_ids = final_ids.data();
  vec.reset(0, out);
  CHECK(ids == std::vector<std::int32_t>{-1, 0});  // t = 0
  const std::vector<double> act(2, 0.0);
  vec.step(act.data(), out);
  CHECK(ids == std::vector<std::int32_t>{1, 0});  // t = 1
  CHECK(final_ids == std::vector<std::int32_t>{-1, -1});  // no episode ended
  vec.step(act.data(), out);
  vec.step(act.data(), out);  // t = 3 ends it: its last ids are t = 3's, the new episode's t = 0's
  CHECK(final_ids == std::vector<std::int32_t>{1, 0});
  CHECK(ids == std::vector<std::int32_t>{-1, 0});
  // an env without a set of records has none to report
  CHECK(VecEnv(CountingEnv(), 1).neighbour_records() == 0);
}
