#pragma once
// Plain data shared by environments, policies, learners and the evaluator.

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace spa {

/// Row-major array, one row per agent: observations [n_agents, obs_dim], actions [n_agents, act_dim].
/// Row-major so that a row is contiguous and a whole array can be copied into a tensor at once.
using AgentArray = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A box space for one agent: component k lies in [low[k], high[k]].
struct BoxSpec {
  std::vector<double> low;
  std::vector<double> high;
  /// Components that wrap from high back to low (an angle over pi); empty: none do.
  std::vector<bool> periodic;
  int dim() const { return static_cast<int>(low.size()); }
};

/// How an episode stands after a step. Success, collision and crossing terminate (no bootstrap);
/// timeout truncates (the critic bootstraps).
enum class Outcome : std::uint8_t { kRunning = 0, kSuccess, kCollision, kCrossing, kTimeout };

const char* outcome_name(Outcome outcome);

/// What one env step returns. Owned by the env and overwritten by the next step.
struct StepResult {
  AgentArray observations;     ///< [n_agents, obs_dim], after the move
  Eigen::ArrayXd rewards;      ///< [n_agents], the weighted sum of the terms
  AgentArray reward_terms;     ///< [n_agents, the env's terms]: the reward's unweighted terms, in an order the env names (may be empty)
  Eigen::ArrayXd force;        ///< [n_agents], applied force magnitude F in units/step^2
  Eigen::ArrayXd flock_distance;  ///< [n_agents], d_f after the move, in units
  bool terminated = false;     ///< success, collision or crossing
  bool truncated = false;      ///< timeout
  Outcome outcome = Outcome::kRunning;
  int t = 0;                   ///< steps taken in this episode, including this one
};

}  // namespace spa
