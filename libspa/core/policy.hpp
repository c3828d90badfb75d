#pragma once
// The abstract decentralised policy: maps every agent's observation to its action.

#include <memory>
#include <string>

#include "spa/core/types.hpp"

namespace spa {

class Policy {
 public:
  virtual ~Policy() = default;

  virtual std::string name() const = 0;

  /// Deterministic actions. observations [n_agents, obs_dim] (row i is agent i) ->
  /// actions [n_agents, act_dim] in the normalised box [-1, 1]^act_dim. `actions` is resized.
  virtual void act(const AgentArray& observations, AgentArray& actions) = 0;

  /// An independent copy (for evaluation threads); acting on one never affects another.
  virtual std::unique_ptr<Policy> clone() const = 0;
};

}  // namespace spa
