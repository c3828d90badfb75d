#pragma once
// MPE2's simple_spread_v3 with continuous actions (MPE2 commit dbd68d2; docs/envs.md,
// "MPE's simple_spread").
// The pure parts are free functions of a validated MpeSpreadConfig and a mutable MpeSpreadState
// (reset_state, step_state, observe); MpeSpreadEnv is a thin owner of one config, one state and
// the reused StepResult buffers.
//
// Observation of agent i (MPE2's order): self_vel (2), self_pos (2), landmarks (2 each: landmark
// minus self), others (2 each: other minus self; 3 with others_as_set's presence flag), comm
// (2 zeros per other: every agent is silent). Action: (no_action, move_left, move_right,
// move_down, move_up) in [-1, 1]^5; a = (u + 1) / 2 is MPE2's [0, 1] action and the force is
// sensitivity (a[2] - a[1], a[4] - a[3]).

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

#include "spa/core/multi_agent_env.hpp"
#include "spa/mpe_spread/mpe_spread_config.hpp"
#include "spa/mpe_spread/mpe_spread_spec.hpp"

namespace spa {

/// One episode's mutable state; rows are agents or landmarks, columns x, y in world units.
struct MpeSpreadState {
  std::uint64_t seed = 0;          ///< the seed reset drew this episode from
  Eigen::ArrayX2d agent_pos;       ///< [n, 2] agent centres
  Eigen::ArrayX2d agent_vel;       ///< [n, 2] units per time unit
  Eigen::ArrayX2d landmark_pos;    ///< [landmarks, 2] (landmarks never move)
  int t = 0;                       ///< steps taken in this episode
  SpreadOutcome outcome = SpreadOutcome::kRunning;
};

// --- pure functions (of a validated config) -------------------------------------------------

/// Draws an episode from the seed alone: each agent's x then y uniform in [-h, h), agents in
/// order, then each landmark's, velocities zero (MPE2's reset_world order, drawn with spa::Rng).
void reset_state(const MpeSpreadConfig& config, std::uint64_t seed, MpeSpreadState& state);

/// One env step: validates and clips `actions` [n, 5] into [-1, 1], moves the agents (MPE2's
/// World.step), classifies the outcome and fills `out` (resized only when its shapes differ).
/// Throws std::invalid_argument on a wrong shape or a non-finite action (the state is then
/// unchanged) and std::logic_error when the episode has already ended. Under others_as_set,
/// `neighbour_ids` (nullable) receives observed_neighbours' ids of the new state.
void step_state(const MpeSpreadConfig& config, MpeSpreadState& state, const AgentArray& actions,
                StepResult& out, std::vector<int>* neighbour_ids = nullptr);

/// Observations [n, observation_dim] of the current state; resized if needed. `neighbour_ids`
/// (nullable) as in step_state.
void observe(const MpeSpreadConfig& config, const MpeSpreadState& state, AgentArray& observations,
             std::vector<int>* neighbour_ids = nullptr);

/// The global reward: minus the sum over landmarks (in index order) of the nearest agent's
/// centre distance (MPE2's Scenario.global_reward).
double spread_global_reward(const MpeSpreadState& state);
/// Other agents whose disc overlaps agent i's: centre distance < 2 agent_size (MPE2's
/// is_collision, never counting i itself).
int spread_collisions(const MpeSpreadConfig& config, const MpeSpreadState& state, int i);
/// Whether every landmark has an agent centre closer than coverage_threshold.
bool spread_all_covered(const MpeSpreadConfig& config, const MpeSpreadState& state);

/// Throws std::invalid_argument unless every array of `state` has the config's shape, its values
/// are finite, 0 <= t <= max_cycles and the outcome is one of the spec's.
void check_state(const MpeSpreadConfig& config, const MpeSpreadState& state);

/// The observation box of one agent (unbounded, as MPE2's; the presence flags in [0, 1]) with its
/// slices "self_vel", "self_pos", "landmarks", "others" (a set of num_agent_neighbors members
/// under others_as_set), "comm".
BoxSpec mpe_spread_observation_spec(const MpeSpreadConfig& config);
/// [-1, 1]^5 with the slices "no_action", "move_left", "move_right", "move_down", "move_up".
BoxSpec mpe_spread_action_spec();

// --- the env --------------------------------------------------------------------------------

class MpeSpreadEnv final : public MultiAgentEnv {
 public:
  /// Validates the config (std::invalid_argument). The env needs reset() before step().
  explicit MpeSpreadEnv(const MpeSpreadConfig& config = MpeSpreadConfig{});

  int num_agents() const override { return config_.num_agents; }
  const BoxSpec& observation_spec() const override { return observation_spec_; }
  const BoxSpec& action_spec() const override { return action_spec_; }
  int max_episode_steps() const override { return config_.max_cycles; }
  const EpisodeSpec& episode_spec() const override { return mpe_spread_episode_spec(); }

  const AgentArray& reset(std::uint64_t seed) override;
  const StepResult& step(const AgentArray& actions) override;
  std::unique_ptr<MultiAgentEnv> clone() const override;
  /// under others_as_set, who fills each of the k other-agent records (the last reset, step or
  /// set_state); else empty
  void observed_neighbours(std::vector<int>& ids) const override { ids = neighbour_ids_; }

  /// the config, num_landmarks resolved
  const MpeSpreadConfig& config() const { return config_; }
  const MpeSpreadState& state() const { return state_; }
  /// The last result; after reset() or set_state() only its observations and flags are
  /// meaningful (rewards, terms and info zero).
  const StepResult& last_result() const { return result_; }

  /// Replaces the state with a given one (an MPE2 trace's initial state, a hand-built one) and
  /// recomputes the observations; stepping continues from it. Throws std::invalid_argument when
  /// check_state refuses it.
  const AgentArray& set_state(const MpeSpreadState& state);

 private:
  void start_from_state();

  MpeSpreadConfig config_;
  MpeSpreadState state_;
  StepResult result_;
  std::vector<int> neighbour_ids_;
  BoxSpec observation_spec_;
  BoxSpec action_spec_;
  bool has_episode_ = false;
};

}  // namespace spa
