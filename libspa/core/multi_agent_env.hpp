#pragma once
// The abstract multi-agent environment: the only view learners and the evaluator have of a simulator.

#include <cstdint>
#include <memory>
#include <vector>

#include "spa/core/types.hpp"

namespace spa {

class MultiAgentEnv {
 public:
  virtual ~MultiAgentEnv() = default;

  virtual int num_agents() const = 0;
  /// Per-agent observation space (every agent has the same one).
  virtual const BoxSpec& observation_spec() const = 0;
  /// Per-agent action space: the normalised box [-1, 1]^act_dim.
  virtual const BoxSpec& action_spec() const = 0;
  virtual int max_episode_steps() const = 0;
  /// The env's outcomes, reward terms, info columns and evaluation metrics (valid as long as
  /// the env; the same for every episode).
  virtual const EpisodeSpec& episode_spec() const = 0;

  /// Starts an episode; a pure function of the seed and the configuration.
  /// Returns observations [n_agents, obs_dim], valid until the next call.
  virtual const AgentArray& reset(std::uint64_t seed) = 0;

  /// Applies actions [n_agents, act_dim]. Out-of-box actions are clipped (the angle wraps);
  /// non-finite actions or a wrong shape throw std::invalid_argument; stepping a finished
  /// episode throws std::logic_error. The result is valid until the next call.
  virtual const StepResult& step(const AgentArray& actions) = 0;

  /// Who fills each record of the observation's set of neighbours (the observation spec's slice
  /// with members = k > 0), for the observations the last reset() or step() returned: ids
  /// [n_agents * k], agent i's records at i * k, each an agent index or -1 for padding. Leaves
  /// ids empty when the observation has no such set. A learner whose critic reads the
  /// neighbours' actions needs it; a policy never does (it sees the observation only).
  virtual void observed_neighbours(std::vector<int>& ids) const { ids.clear(); }

  /// An independent copy with the same configuration (for evaluation threads).
  virtual std::unique_ptr<MultiAgentEnv> clone() const = 0;
};

}  // namespace spa
