#pragma once
// A tiny stand-in env and sub-optimal policy for the learner tests: n point agents on the unit
// square steer towards a target. Deterministic from the seed, cheap, and shaped like the real
// task: observations [target - own, others - own, velocity], actions (thrust u0, angle u1). Its
// outcomes, info and metrics are its own (success, out of bounds, timeout; the thrust), not the
// flocking env's.

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "spa/core/multi_agent_env.hpp"
#include "spa/core/policy.hpp"
#include "spa/core/rng.hpp"

namespace spa::test {

class PointFlockEnv final : public MultiAgentEnv {
 public:
  // success is not code 1 as in the flocking env, so code that assumed it would fail here
  enum Outcome : int { kRunning = 0, kOutOfBounds, kSuccess, kTimeout };

  /// n agents, episodes of at most max_steps; success when every agent is within `arrival` of
  /// the target
  explicit PointFlockEnv(int n = 3, int max_steps = 20, double arrival = 0.08)
      : n_(n), max_steps_(max_steps), arrival_(arrival) {
    const int obs_dim = 2 + 2 * (n - 1) + 2;
    obs_spec_.low.assign(obs_dim, -1.0);
    obs_spec_.high.assign(obs_dim, 1.0);
    act_spec_.low = {-1.0, -1.0};
    act_spec_.high = {1.0, 1.0};
    act_spec_.periodic = {false, true};  // (thrust, angle / pi), as the polar flocking actions
    episode_.outcomes = {"running", "out_of_bounds", "success", "timeout"};
    episode_.success_outcome = kSuccess;
    episode_.info = {{"thrust", InfoSpec::Reduce::kSumOverAgentSteps}};
    using Of = MetricSpec::Of;
    episode_.metrics = {{"success_rate", Of::kOutcomeRate, kSuccess},
                        {"out_of_bounds_rate", Of::kOutcomeRate, kOutOfBounds},
                        {"reward", Of::kReturn, 0},
                        {"time_steps", Of::kLength, 0},
                        {"thrust", Of::kInfo, 0}};
  }
  int num_agents() const override { return n_; }
  const BoxSpec& observation_spec() const override { return obs_spec_; }
  const BoxSpec& action_spec() const override { return act_spec_; }
  int max_episode_steps() const override { return max_steps_; }
  const EpisodeSpec& episode_spec() const override { return episode_; }

  const AgentArray& reset(std::uint64_t seed) override {
    Rng rng(seed);
    target_ = {rng.uniform(0.1, 0.9), rng.uniform(0.1, 0.9)};
    const double cx = rng.uniform(0.3, 0.7), cy = rng.uniform(0.3, 0.7);
    pos_ = AgentArray(n_, 2);
    vel_ = AgentArray::Zero(n_, 2);
    for (int i = 0; i < n_; ++i) {
      pos_(i, 0) = cx + rng.uniform(-0.1, 0.1);
      pos_(i, 1) = cy + rng.uniform(-0.1, 0.1);
    }
    result_ = StepResult{};
    result_.rewards = Eigen::ArrayXd::Zero(n_);
    result_.info = AgentArray::Zero(n_, 1);
    result_.reward_terms = AgentArray::Zero(n_, 0);  // a stand-in: its reward has no terms
    observe();
    return result_.observations;
  }

  const StepResult& step(const AgentArray& actions) override {
    result_.t += 1;
    bool out = false, arrived = true;
    for (int i = 0; i < n_; ++i) {
      const double d0 = distance(i);
      const double thrust = (std::clamp(actions(i, 0), -1.0, 1.0) + 1.0) * 0.5 * 0.02;
      const double phi = actions(i, 1) * M_PI;
      vel_(i, 0) = 0.9 * vel_(i, 0) + thrust * std::cos(phi);
      vel_(i, 1) = 0.9 * vel_(i, 1) + thrust * std::sin(phi);
      pos_.row(i) += vel_.row(i);
      const double d1 = distance(i);
      result_.rewards[i] = 10.0 * (d0 - d1) - 0.01;
      result_.info(i, 0) = thrust;
      out = out || pos_(i, 0) < 0 || pos_(i, 0) > 1 || pos_(i, 1) < 0 || pos_(i, 1) > 1;
      arrived = arrived && d1 < arrival_;
    }
    result_.outcome = out ? kOutOfBounds : arrived ? kSuccess : result_.t >= max_steps_ ? kTimeout : kRunning;
    result_.terminated = out || arrived;
    result_.truncated = result_.outcome == kTimeout;
    observe();
    return result_;
  }

  std::unique_ptr<MultiAgentEnv> clone() const override {
    return std::make_unique<PointFlockEnv>(*this);
  }

 private:
  double distance(int i) const {
    return std::hypot(target_[0] - pos_(i, 0), target_[1] - pos_(i, 1));
  }
  void observe() {
    AgentArray& o = result_.observations;
    o.resize(n_, obs_spec_.dim());
    for (int i = 0; i < n_; ++i) {
      int c = 0;
      o(i, c++) = target_[0] - pos_(i, 0);
      o(i, c++) = target_[1] - pos_(i, 1);
      for (int j = 0; j < n_; ++j) {
        if (j == i) continue;
        o(i, c++) = pos_(j, 0) - pos_(i, 0);
        o(i, c++) = pos_(j, 1) - pos_(i, 1);
      }
      o(i, c++) = vel_(i, 0) * 20.0;
      o(i, c++) = vel_(i, 1) * 20.0;
    }
  }

  int n_, max_steps_;
  double arrival_;
  BoxSpec obs_spec_, act_spec_;
  EpisodeSpec episode_;
  std::array<double, 2> target_{};
  AgentArray pos_, vel_;
  StepResult result_;
};

/// mu for PointFlockEnv: thrust proportional to the target distance, heading at the target.
class SteerToTarget final : public Policy {
 public:
  std::string name() const override { return "steer"; }
  void act(const AgentArray& obs, AgentArray& actions) override {
    actions.resize(obs.rows(), 2);
    for (Eigen::Index i = 0; i < obs.rows(); ++i) {
      const double d = std::hypot(obs(i, 0), obs(i, 1));
      actions(i, 0) = std::min(1.0, 4.0 * d) * 2.0 - 1.0;
      actions(i, 1) = std::atan2(obs(i, 1), obs(i, 0)) / M_PI;
      if (actions(i, 1) >= 1.0) actions(i, 1) = -1.0;
    }
  }
  std::unique_ptr<Policy> clone() const override { return std::make_unique<SteerToTarget>(); }
};

}  // namespace spa::test
