#pragma once
// A small task defined outside spa-marl's tree, to show what a new env takes: rendezvous. n
// agents spawn at random in a square of the plane and must all come within a radius of their
// centroid; each sees where the others are, relative to itself. Its sub-optimal controller, local-centroid,
// steers every agent to the centroid of the agents within a sensing radius: agents that start
// far apart form separate clusters and never meet, which is what a learner has to fix.

#include <cstdint>
#include <memory>
#include <vector>

#include "spa/core/config_io.hpp"
#include "spa/core/multi_agent_env.hpp"
#include "spa/core/policy.hpp"

namespace rendezvous {

/// The env's section "env" of the experiment document.
struct RendezvousConfig {
  int num_agents = 4;           ///< n
  int max_steps = 50;           ///< steps before the episode is cut (truncated)
  double dt = 0.1;              ///< time step
  double max_speed = 1.0;       ///< speed of an action component at 1 (units per time unit)
  double arena = 1.0;           ///< agents spawn in [-arena, arena]^2 (the plane has no walls)
  double gather_radius = 0.15;  ///< gathered: every agent within this of the centroid
  double gather_bonus = 10.0;   ///< reward of every agent on the step the group gathers
  double action_cost = 0.01;    ///< reward -= action_cost * |u|^2
  /// Throws std::invalid_argument naming the field, its value and what is allowed.
  void validate() const;
};
void to_json(spa::Json& j, const RendezvousConfig& c);
void from_json(const spa::Json& j, RendezvousConfig& c);

/// The local-centroid controller's section "centroid".
struct CentroidConfig {
  double sense_radius = 0.8;  ///< the agents it steers towards (its own position included)
  double gain = 4.0;          ///< action = clip(gain * (local centroid - position), -1, 1)
  void validate() const;
};
void to_json(spa::Json& j, const CentroidConfig& c);
void from_json(const spa::Json& j, CentroidConfig& c);

/// Outcome codes (0: running) and info columns.
enum Outcome : int { kRunning = 0, kGathered = 1, kApart = 2 };
const spa::EpisodeSpec& episode_spec();

/// The state of an episode: plain data, stepped by step().
struct State {
  std::vector<double> x, y;  ///< positions
  int t = 0;
  bool done = false;
};

class RendezvousEnv final : public spa::MultiAgentEnv {
 public:
  explicit RendezvousEnv(RendezvousConfig config);
  int num_agents() const override { return config_.num_agents; }
  const spa::BoxSpec& observation_spec() const override { return obs_spec_; }
  const spa::BoxSpec& action_spec() const override { return act_spec_; }
  int max_episode_steps() const override { return config_.max_steps; }
  const spa::EpisodeSpec& episode_spec() const override { return rendezvous::episode_spec(); }
  const spa::AgentArray& reset(std::uint64_t seed) override;
  const spa::StepResult& step(const spa::AgentArray& actions) override;
  std::unique_ptr<spa::MultiAgentEnv> clone() const override { return std::make_unique<RendezvousEnv>(config_); }

 private:
  void observe(spa::AgentArray& obs) const;
  RendezvousConfig config_;
  spa::BoxSpec obs_spec_, act_spec_;
  State state_;
  spa::AgentArray reset_obs_;
  spa::StepResult result_;
};

/// local-centroid: reads only the observation (the others' offsets).
class CentroidPolicy final : public spa::Policy {
 public:
  CentroidPolicy(const RendezvousConfig& env, CentroidConfig config);
  std::string name() const override { return "local-centroid"; }
  void act(const spa::AgentArray& observations, spa::AgentArray& actions) override;
  std::unique_ptr<spa::Policy> clone() const override { return std::make_unique<CentroidPolicy>(*this); }

 private:
  double arena_;
  CentroidConfig config_;
};

/// Adds "rendezvous" to spa-marl's registry of environments (spa::register_env).
void register_rendezvous();

}  // namespace rendezvous
