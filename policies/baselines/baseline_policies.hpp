#pragma once
// Two reference policies for reading the reward scale (the fidelity question of SPEC 5): what
// standing still earns, and what crashing does. Neither is in the paper; they bound the returns
// the learners and the APF controller are compared with. Pure functions of one agent's
// observation, read and written through the env's FlockingLayout.

#include <memory>
#include <string>

#include "spa/core/policy.hpp"
#include "spa/flocking/flocking_config.hpp"
#include "spa/flocking/flocking_layout.hpp"

namespace spa {

/// Zero force on every step: the agents stay where they spawned until the episode times out.
class StandStillPolicy final : public Policy {
 public:
  explicit StandStillPolicy(const FlockingConfig& env);
  std::string name() const override { return "still"; }
  void act(const AgentArray& observations, AgentArray& actions) override;
  std::unique_ptr<Policy> clone() const override;

 private:
  FlockingConfig env_;
  FlockingLayout layout_;
};

/// Full thrust into the nearest obstacle or wall a rangefinder sees; when none is in range,
/// full thrust away from the target (never towards success) until one is.
class CrashPolicy final : public Policy {
 public:
  explicit CrashPolicy(const FlockingConfig& env);
  std::string name() const override { return "crash"; }
  void act(const AgentArray& observations, AgentArray& actions) override;
  std::unique_ptr<Policy> clone() const override;

  /// One agent: obs [observation_dim] -> action [action_dim] in the normalised box.
  void act_one(const double* obs, double* action) const;

 private:
  FlockingConfig env_;
  FlockingLayout layout_;
};

}  // namespace spa
