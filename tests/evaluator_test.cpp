#include <catch2/catch.hpp>

#include <cmath>

#include "apf/apf_policy.hpp"
#include "core/evaluator.hpp"
#include "flocking/flocking_env.hpp"

namespace {

// A scripted env: seed % 3 picks the episode (0: success at t = 2, 1: collision at t = 1,
// 2: timeout at t = 3); agent 0 earns 1 per step, agent 1 earns 3; d_f is 0.5 and 1.5;
// the force is the thrust F = (u0 + 1) / 2 * 0.5.
class ScriptedEnv final : public spa::MultiAgentEnv {
 public:
  ScriptedEnv() {
    spec_.low = {-1, -1};
    spec_.high = {1, 1};
    obs_ = spa::AgentArray::Zero(2, 2);
  }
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
    r_.flock_distance = Eigen::ArrayXd(2);
    r_.flock_distance << 0.5, 1.5;
    r_.force = (a.col(0) + 1.0) / 2.0 * 0.5;
    if (kind_ == 0 && r_.t == 2) r_.outcome = spa::Outcome::kSuccess;
    if (kind_ == 1 && r_.t == 1) r_.outcome = spa::Outcome::kCollision;
    if (kind_ == 2 && r_.t == 3) r_.outcome = spa::Outcome::kTimeout;
    r_.terminated = r_.outcome == spa::Outcome::kSuccess || r_.outcome == spa::Outcome::kCollision;
    r_.truncated = r_.outcome == spa::Outcome::kTimeout;
    return r_;
  }
  std::unique_ptr<spa::MultiAgentEnv> clone() const override {
    return std::make_unique<ScriptedEnv>(*this);
  }

 private:
  spa::BoxSpec spec_;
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

TEST_CASE("the seven metrics match hand-computed values") {
  spa::EvalConfig cfg;
  cfg.episodes = 6;
  cfg.seed_base = 0;
  cfg.threads = 1;
  const auto res = spa::evaluate(ScriptedEnv{}, HalfThrust{}, cfg);
  const auto& m = res.metrics;
  // outcomes S C T S C T; lengths 2 1 3 2 1 3
  CHECK(m.episodes == 6);
  CHECK(m.success_rate.mean == Approx(1.0 / 3.0));
  CHECK(m.collision_rate.mean == Approx(1.0 / 3.0));
  CHECK(m.crossing_rate.mean == 0.0);
  // sample variance of 2-of-6 ones: (2 (2/3)^2 + 4 (1/3)^2) / 5 = 4/15; stderr sqrt(4/15/6)
  CHECK(m.success_rate.stderr_ == Approx(std::sqrt(4.0 / 90.0)));
  CHECK(m.time_steps.mean == Approx(2.0));
  // per-step mean over agents is (1 + 3) / 2 = 2, so the return is 2 * length
  CHECK(m.reward.mean == Approx(4.0));
  CHECK(m.flock_distance.mean == Approx(1.0));
  CHECK(m.flock_distance.stderr_ == 0.0);
  // F = 0.75 * 0.5 = 0.375 per agent-step; 2 agents * mean length 2 * 0.375
  CHECK(m.force.mean == Approx(1.5));
  REQUIRE(res.episodes.size() == 6);
  CHECK(res.episodes[4].seed == 4);
  CHECK(res.episodes[4].outcome == spa::Outcome::kCollision);
  CHECK(res.episodes[5].ret == Approx(6.0));
}

TEST_CASE("pooling over seeds takes the mean and standard error of the per-seed means") {
  spa::EvalMetrics a, b;
  a.episodes = b.episodes = 10;
  a.success_rate.mean = 0.2;
  b.success_rate.mean = 0.6;
  const auto p = spa::pool_over_seeds({a, b});
  CHECK(p.episodes == 20);
  CHECK(p.success_rate.mean == Approx(0.4));
  // sample std of {0.2, 0.6} is 0.2828; / sqrt(2) = 0.2
  CHECK(p.success_rate.stderr_ == Approx(0.2));
}

TEST_CASE("metrics JSON round-trips and the CSV has one row per episode") {
  spa::EvalConfig cfg;
  cfg.episodes = 3;
  cfg.seed_base = 0;
  const auto res = spa::evaluate(ScriptedEnv{}, HalfThrust{}, cfg);
  const auto back = spa::metrics_from_json(spa::to_json(res.metrics));
  CHECK(spa::to_json(back) == spa::to_json(res.metrics));
  const std::string csv = spa::episodes_csv(res.episodes);
  CHECK(csv.rfind("seed,outcome,length,return,flock_distance,force\n", 0) == 0);
  // force: 2 agents x 1 step x 0.375
  CHECK(csv.find("1,collision,1,2,1,0.75\n") != std::string::npos);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 4);
  CHECK_THROWS_AS(spa::metrics_from_json(spa::Json{{"episodes", 3}}), std::invalid_argument);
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
  CHECK(spa::episodes_csv(one.episodes) == spa::episodes_csv(two.episodes));
}
