#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "spa/apf/apf_policy.hpp"
#include "spa/core/evaluator.hpp"
#include "spa/flocking/flocking_env.hpp"

namespace {

enum ScriptedOutcome : int { kRunning = 0, kReached, kHit, kOutOfTime };

// A scripted env with a spec of its own (not the flocking one): seed % 3 picks the episode
// (0: reached at t = 2, 1: hit at t = 1, 2: out of time at t = 3); agent 0 earns 1 per step,
// agent 1 earns 3; its info is a spread of 0.5 t and 1.5 t (averaged over an episode's
// agent-steps: (L + 1) / 2 for length L) and the thrust (u0 + 1) / 2 * 0.5 (summed).
class ScriptedEnv final : public spa::MultiAgentEnv {
 public:
  ScriptedEnv() {
    spec_.low = {-1, -1};
    spec_.high = {1, 1};
    obs_ = spa::AgentArray::Zero(2, 2);
    episode_.outcomes = {"running", "reached", "hit", "out_of_time"};
    episode_.success_outcome = kReached;
    episode_.info = {{"spread", spa::InfoSpec::Reduce::kMeanOverAgentSteps},
                     {"thrust", spa::InfoSpec::Reduce::kSumOverAgentSteps}};
    using Of = spa::MetricSpec::Of;
    episode_.metrics = {{"reach_rate", Of::kOutcomeRate, kReached}, {"hit_rate", Of::kOutcomeRate, kHit},
                        {"reward", Of::kReturn, 0},  {"spread", Of::kInfo, 0},
                        {"steps", Of::kLength, 0},   {"thrust", Of::kInfo, 1}};
  }
  /// The shape of its info block, whatever the spec says (other than [2, 2]: a wrong env).
  int info_rows = 2, info_columns = 2;
  const spa::EpisodeSpec& episode_spec() const override { return episode_; }
  spa::EpisodeSpec& mutable_spec() { return episode_; }
  int num_agents() const override { return 2; }
  const spa::BoxSpec& observation_spec() const override { return spec_; }
  const spa::BoxSpec& action_spec() const override { return spec_; }
  int max_episode_steps() const override { return 3; }
  const spa::AgentArray& reset(std::uint64_t seed) override {
    kind_ = seed % 3;
    r_ = spa::StepResult{};
    r_.observations = obs_;
    return obs_;
  }
  const spa::StepResult& step(const spa::AgentArray& a) override {
    r_.t += 1;
    r_.rewards = Eigen::ArrayXd(2);
    r_.rewards << 1.0, 3.0;
    r_.info = spa::AgentArray::Zero(info_rows, info_columns);
    if (info_rows == 2 && info_columns == 2) {
      r_.info.col(0) << 0.5 * r_.t, 1.5 * r_.t;
      r_.info.col(1) = (a.col(0) + 1.0) / 2.0 * 0.5;
    }
    if (kind_ == 0 && r_.t == 2) r_.outcome = kReached;
    if (kind_ == 1 && r_.t == 1) r_.outcome = kHit;
    if (kind_ == 2 && r_.t == 3) r_.outcome = kOutOfTime;
    r_.terminated = r_.outcome == kReached || r_.outcome == kHit;
    r_.truncated = r_.outcome == kOutOfTime;
    return r_;
  }
  std::unique_ptr<spa::MultiAgentEnv> clone() const override {
    return std::make_unique<ScriptedEnv>(*this);
  }

 private:
  spa::BoxSpec spec_;
  spa::EpisodeSpec episode_;
  spa::AgentArray obs_;
  spa::StepResult r_;
  std::uint64_t kind_ = 0;
};

class HalfThrust final : public spa::Policy {
 public:
  std::string name() const override { return "half"; }
  void act(const spa::AgentArray& obs, spa::AgentArray& actions) override {
    actions = spa::AgentArray::Constant(obs.rows(), 2, 0.5);
  }
  std::unique_ptr<spa::Policy> clone() const override { return std::make_unique<HalfThrust>(); }
};

}  // namespace

TEST_CASE("the env's metrics match hand-computed values, in the env's order") {
  spa::EvalConfig cfg;
  cfg.episodes = 7;
  cfg.seed_base = 0;
  cfg.threads = 1;
  const auto res = spa::evaluate(ScriptedEnv{}, HalfThrust{}, cfg);
  const auto& m = res.metrics;
  // outcomes R H O R H O R; lengths 2 1 3 2 1 3 2
  CHECK(m.episodes == 7);
  CHECK(m.names == std::vector<std::string>{"reach_rate", "hit_rate", "reward", "spread", "steps", "thrust"});
  REQUIRE(m.values.size() == 6);
  CHECK(m.at("reach_rate").mean == Approx(3.0 / 7.0));
  CHECK(m.at("hit_rate").mean == Approx(2.0 / 7.0));
  // sample variance of 3-of-7 ones: (3 (4/7)^2 + 4 (3/7)^2) / 6 = 2/7; stderr sqrt(2/7/7)
  CHECK(m.at("reach_rate").stderr_ == Approx(std::sqrt(2.0) / 7.0));
  CHECK(m.at("steps").mean == Approx(2.0));
  // per-step mean over agents is (1 + 3) / 2 = 2, so the return is 2 * length
  CHECK(m.at("reward").mean == Approx(4.0));
  // (L + 1) / 2 per episode: 1.5 1 2 1.5 1 2 1.5, mean 1.5, sample variance 1/6
  CHECK(m.at("spread").mean == Approx(1.5));
  CHECK(m.at("spread").stderr_ == Approx(std::sqrt(1.0 / 42.0)));
  // 0.75 * 0.5 = 0.375 per agent-step, summed: 2 agents * mean length 2 * 0.375
  CHECK(m.at("thrust").mean == Approx(1.5));
  CHECK(&m.at("thrust") == &m.values[5]);
  CHECK_THROWS_WITH(m.at("success_rate"), Catch::Contains("no metric \"success_rate\"") &&
                                              Catch::Contains("reach_rate, hit_rate"));
  REQUIRE(res.episodes.size() == 7);
  CHECK(res.episodes[4].seed == 4);
  CHECK(res.episodes[4].outcome == kHit);
  CHECK(res.episodes[5].ret == Approx(6.0));
  CHECK(res.episodes[5].info == std::vector<double>{2.0, 2.25});
}

TEST_CASE("the table follows the spec: another order, no info, a rate of an outcome that never happens") {
  ScriptedEnv env;
  env.info_columns = 0;
  spa::EpisodeSpec& s = env.mutable_spec();
  s.info.clear();
  using Of = spa::MetricSpec::Of;
  s.metrics = {{"steps", Of::kLength, 0}, {"out_rate", Of::kOutcomeRate, kOutOfTime},
               {"reach_rate", Of::kOutcomeRate, kReached}};
  s.outcomes.push_back("never");
  s.metrics.push_back({"never_rate", Of::kOutcomeRate, 4});
  spa::EvalConfig cfg;
  cfg.episodes = 3;
  cfg.seed_base = 0;
  const auto res = spa::evaluate(env, HalfThrust{}, cfg);
  CHECK(res.metrics.names == std::vector<std::string>{"steps", "out_rate", "reach_rate", "never_rate"});
  CHECK(res.metrics.values[0].mean == Approx(2.0));
  CHECK(res.metrics.values[1].mean == Approx(1.0 / 3.0));
  CHECK(res.metrics.values[2].mean == Approx(1.0 / 3.0));
  CHECK(res.metrics.values[3].mean == 0.0);
  CHECK(res.episodes[0].info.empty());
  CHECK(spa::episodes_csv(res.episodes, s) == "seed,outcome,length,return\n0,reached,2,4\n1,hit,1,2\n2,out_of_time,3,6\n");
}

TEST_CASE("an env whose step disagrees with its spec, or whose spec does not hold, is refused") {
  spa::EvalConfig cfg;
  cfg.episodes = 2;
  cfg.threads = 1;
  ScriptedEnv wrong_info;
  wrong_info.info_columns = 1;
  CHECK_THROWS_WITH(spa::evaluate(wrong_info, HalfThrust{}, cfg),
                    Catch::Contains("info of shape [2, 1]") && Catch::Contains("says [2, 2]"));
  ScriptedEnv wrong_rows;
  wrong_rows.info_rows = 1;
  CHECK_THROWS_WITH(spa::evaluate(wrong_rows, HalfThrust{}, cfg), Catch::Contains("info of shape [1, 2]"));
  ScriptedEnv wrong_terms;
  wrong_terms.mutable_spec().reward_terms = {"progress"};
  CHECK_THROWS_WITH(spa::evaluate(wrong_terms, HalfThrust{}, cfg),
                    Catch::Contains("reward_terms of shape [0, 0]") && Catch::Contains("says [2, 1]"));
  ScriptedEnv bad_spec;
  bad_spec.mutable_spec().metrics[5].index = 2;
  CHECK_THROWS_WITH(spa::evaluate(bad_spec, HalfThrust{}, cfg), Catch::Contains("\"thrust\" reads info column 2"));
}

namespace {

// four agents, one step, an info column whose sum depends on the order of the additions
class FourAgents final : public spa::MultiAgentEnv {
 public:
  FourAgents() {
    box_.low = {-1};
    box_.high = {1};
    spec_.outcomes = {"running", "done"};
    spec_.info = {{"x", spa::InfoSpec::Reduce::kSumOverAgentSteps}};
    spec_.metrics = {{"x", spa::MetricSpec::Of::kInfo, 0}};
  }
  int num_agents() const override { return 4; }
  const spa::BoxSpec& observation_spec() const override { return box_; }
  const spa::BoxSpec& action_spec() const override { return box_; }
  int max_episode_steps() const override { return 1; }
  const spa::EpisodeSpec& episode_spec() const override { return spec_; }
  const spa::AgentArray& reset(std::uint64_t) override {
    r_ = spa::StepResult{};
    r_.observations = spa::AgentArray::Zero(4, 1);
    return r_.observations;
  }
  const spa::StepResult& step(const spa::AgentArray&) override {
    r_.rewards = Eigen::ArrayXd::Zero(4);
    r_.info = spa::AgentArray(4, 1);
    r_.info.col(0) << 1e16, 1.0, -1e16, 1.0;
    r_.t = 1;
    r_.outcome = 1;
    r_.terminated = true;
    return r_;
  }
  std::unique_ptr<spa::MultiAgentEnv> clone() const override { return std::make_unique<FourAgents>(*this); }

 private:
  spa::BoxSpec box_;
  spa::EpisodeSpec spec_;
  spa::StepResult r_;
};

}  // namespace

TEST_CASE("a step's info is summed over agents as a contiguous Eigen sum, as results always were") {
  // in order the sum is ((1e16 + 1) - 1e16) + 1 = 1; Eigen's SIMD pairs give (1e16 - 1e16) + (1 + 1)
  Eigen::ArrayXd contiguous(4);
  contiguous << 1e16, 1.0, -1e16, 1.0;
  FourAgents env;
  HalfThrust policy;
  const spa::EpisodeRecord rec = spa::run_episode(env, policy, 0);
  REQUIRE(rec.info.size() == 1);
  CHECK(rec.info[0] == contiguous.sum());
  if (contiguous.sum() == ((1e16 + 1.0) - 1e16) + 1.0) WARN("this build's Eigen sums 4 doubles in order: the case tells nothing here");
}

TEST_CASE("pooling over seeds takes the mean and standard error of the per-seed means") {
  spa::EvalMetrics a, b;
  a.episodes = b.episodes = 10;
  a.names = b.names = {"success_rate", "reward"};
  a.values = {{0.2, 0.01}, {-3.0, 0.1}};
  b.values = {{0.6, 0.02}, {-1.0, 0.1}};
  const auto p = spa::pool_over_seeds({a, b});
  CHECK(p.episodes == 20);
  CHECK(p.names == a.names);
  CHECK(p.at("success_rate").mean == Approx(0.4));
  // sample std of {0.2, 0.6} is 0.2828; / sqrt(2) = 0.2
  CHECK(p.at("success_rate").stderr_ == Approx(0.2));
  CHECK(p.at("reward").mean == Approx(-2.0));
  CHECK(p.at("reward").stderr_ == Approx(1.0));
  b.names = {"reward", "success_rate"};
  CHECK_THROWS_WITH(spa::pool_over_seeds({a, b}), Catch::Contains("different metrics"));
  const auto none = spa::pool_over_seeds({});
  CHECK(none.episodes == 0);
  CHECK(none.names.empty());
  CHECK(none.values.empty());
}

TEST_CASE("metrics JSON round-trips and the CSV has one row per episode") {
  spa::EvalConfig cfg;
  cfg.episodes = 3;
  cfg.seed_base = 0;
  const auto res = spa::evaluate(ScriptedEnv{}, HalfThrust{}, cfg);
  const auto back = spa::metrics_from_json(spa::to_json(res.metrics), res.metrics.names);
  CHECK(back.names == res.metrics.names);
  CHECK(spa::to_json(back) == spa::to_json(res.metrics));
  // the names given, in their order (the JSON object's own order is alphabetical)
  const auto two = spa::metrics_from_json(spa::to_json(res.metrics), {"thrust", "reach_rate"});
  CHECK(two.names == std::vector<std::string>{"thrust", "reach_rate"});
  CHECK(two.values[0].mean == res.metrics.at("thrust").mean);
  const std::string csv = spa::episodes_csv(res.episodes, ScriptedEnv{}.episode_spec());
  CHECK(csv.rfind("seed,outcome,length,return,spread,thrust\n", 0) == 0);
  // thrust: 2 agents x 1 step x 0.375
  CHECK(csv.find("1,hit,1,2,1,0.75\n") != std::string::npos);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 4);
  CHECK_THROWS_WITH(spa::metrics_from_json(spa::Json{{"episodes", 3}}, {"reward"}),
                    Catch::Contains("no metric \"reward\""));
}

TEST_CASE("evaluation config is validated") {
  spa::EvalConfig cfg;
  cfg.episodes = 0;
  CHECK_THROWS_WITH(cfg.validate(), Catch::Contains("eval.episodes") && Catch::Contains("0"));
  cfg.episodes = 10;
  cfg.threads = -1;
  CHECK_THROWS_WITH(cfg.validate(), Catch::Contains("eval.threads"));
  cfg.threads = 0;
  cfg.seed_base = 1ULL << 62;
  CHECK_THROWS_WITH(cfg.validate(), Catch::Contains("eval.seed_base"));
  spa::EvalConfig parsed;
  CHECK_THROWS_WITH(spa::from_json(spa::Json{{"episodez", 3}}, parsed), Catch::Contains("eval.episodez"));
}

TEST_CASE("APF evaluation is byte-identical for 1 and 2 threads") {
  spa::FlockingConfig env_cfg;
  spa::ApfConfig apf_cfg;
  spa::FlockingEnv env(env_cfg);
  spa::ApfPolicy apf(apf_cfg, env_cfg);
  spa::EvalConfig cfg;
  cfg.episodes = 60;
  cfg.threads = 1;
  const auto one = spa::evaluate(env, apf, cfg);
  cfg.threads = 2;
  const auto two = spa::evaluate(env, apf, cfg);
  CHECK(spa::to_json(one.metrics).dump() == spa::to_json(two.metrics).dump());
  CHECK(spa::episodes_csv(one.episodes, env.episode_spec()) == spa::episodes_csv(two.episodes, env.episode_spec()));
  CHECK(one.metrics.names == spa::flocking_episode_spec().metric_names());
}
