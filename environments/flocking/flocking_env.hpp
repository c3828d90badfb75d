#pragma once
// The flocking simulator of SPEC sections 1-5. The pure parts are free functions of a constant
// FlockingModel and a mutable FlockingState (reset_state, step_state, observe); FlockingEnv is a
// thin owner of one model, one state and the reused StepResult buffers.

#include <cstdint>
#include <memory>

#include "spa/core/multi_agent_env.hpp"
#include "spa/flocking/flocking_config.hpp"
#include "spa/core/rng.hpp"
#include "spa/flocking/flocking_state.hpp"

namespace spa {

// --- pure functions -------------------------------------------------------------------------

/// Draws an episode from the seed alone (SPEC 1 draw order) into `state`, reusing its buffers.
/// Throws std::runtime_error when the spawn or obstacle draw limits of the model are exhausted.
void reset_state(const FlockingModel& model, std::uint64_t seed, FlockingState& state);
/// One draw of reset's step 3: n points uniform by area in the disc, then whether every pair is
/// at least sqrt(min_spacing2) apart. Any consistent length unit. (FlockingConfig::validate
/// draws with it too, to refuse an agent set the spawn cannot find.)
bool draw_agent_set(Rng& rng, const Eigen::Vector2d& centre, double radius, double min_spacing2,
                    Eigen::ArrayX2d& positions);
/// reset's step 3 under env.spawn = sequential: agent i drawn uniformly by area in the disc until
/// at least sqrt(min_spacing2) from agents 0..i-1, at most max_draws draws each; false when an
/// agent finds no place (the positions are then partial).
bool place_agents_sequentially(Rng& rng, const Eigen::Vector2d& centre, double radius, double min_spacing2,
                               int max_draws, Eigen::ArrayX2d& positions);
FlockingState reset_state(const FlockingModel& model, std::uint64_t seed);

/// One env step: validates and clips `actions` [n, 2] (u0 clipped to [-1, 1], u1 wrapped into
/// [-1, 1)), moves the agents, classifies the outcome (SPEC 4) and fills `out` (resized only
/// when its shapes differ). Throws std::invalid_argument on a wrong shape or a non-finite action
/// (the state is then unchanged) and std::logic_error when the episode has already ended.
/// Under env.neighbours, `neighbour_ids` (nullable) receives observed_neighbours' ids of the new
/// state, found by the same search as the observation.
void step_state(const FlockingModel& model, FlockingState& state, const AgentArray& actions,
                StepResult& out, std::vector<int>* neighbour_ids = nullptr);

/// Observations [n, obs_dim] of the current state (SPEC 3); `observations` is resized if needed.
/// `neighbour_ids` (nullable) as in step_state.
void observe(const FlockingModel& model, const FlockingState& state, AgentArray& observations,
             std::vector<int>* neighbour_ids = nullptr);

/// Under env.neighbours = k: who is in each of the k neighbour records of every agent's
/// observation of `state` (ids [n * k], -1 for padding; the observation's order); else empty.
void observed_neighbours(const FlockingModel& model, const FlockingState& state,
                         std::vector<int>& ids);

/// Writes agent i's observation into row[0 .. obs_dim) and returns its smallest rangefinder
/// reading in px (the surface distance, capped at the detect range, 0 inside an obstacle).
double observe_agent(const FlockingModel& model, const FlockingState& state, int i, double* row);

/// Unit vector of agent i's heading: its velocity direction, or the direction to the target when
/// its speed is below heading_min_speed (or zero); (1, 0) when it also sits on the target centre.
Eigen::Vector2d heading(const FlockingModel& model, const FlockingState& state, int i);

/// d_f of agent i in px: distance to the flock centre (SPEC 3; 0 for a lone agent with `others`).
double flock_distance(const FlockingModel& model, const FlockingState& state, int i);

/// d_tar of agent i in px: centre distance to the target centre.
double target_distance(const FlockingState& state, int i);

/// Whether agent i's disc overlaps an obstacle or reaches beyond a wall (SPEC 4, outcome 1).
bool agent_collides(const FlockingModel& model, const FlockingState& state, int i);

/// The outcome of the current state after a move at step state.t, in SPEC 4's precedence.
Outcome classify_outcome(const FlockingModel& model, const FlockingState& state);

/// Sets prev_target_distance and prev_flock_distance from the current positions (what reset does;
/// useful after building a state by hand).
void update_previous_distances(const FlockingModel& model, FlockingState& state);

/// Throws std::invalid_argument unless every array of `state` has the model's shape.
void check_state_shapes(const FlockingModel& model, const FlockingState& state);

// --- the env --------------------------------------------------------------------------------

class FlockingEnv final : public MultiAgentEnv {
 public:
  /// Validates the config (std::invalid_argument). The env needs reset() before step().
  explicit FlockingEnv(const FlockingConfig& config = FlockingConfig{});

  int num_agents() const override { return model_.num_agents; }
  const BoxSpec& observation_spec() const override { return observation_spec_; }
  const BoxSpec& action_spec() const override { return action_spec_; }
  int max_episode_steps() const override { return model_.episode_steps; }
  const EpisodeSpec& episode_spec() const override { return flocking_episode_spec(); }

  const AgentArray& reset(std::uint64_t seed) override;
  const StepResult& step(const AgentArray& actions) override;
  std::unique_ptr<MultiAgentEnv> clone() const override;
  /// the ids the last reset, step or set_state found with its observation (no second search)
  void observed_neighbours(std::vector<int>& ids) const override {
    if (has_episode_)
      ids = neighbour_ids_;
    else
      spa::observed_neighbours(model_, state_, ids);
  }

  const FlockingConfig& config() const { return config_; }
  const FlockingModel& model() const { return model_; }
  const FlockingState& state() const { return state_; }
  /// The last result; after reset() only its observations are meaningful (t = 0, running).
  const StepResult& last_result() const { return result_; }

  /// Replaces the state with a hand-built one (tests, replays) and recomputes the observations;
  /// stepping continues from it. Throws std::invalid_argument on shapes that do not match.
  const AgentArray& set_state(const FlockingState& state);

 private:
  FlockingConfig config_;
  FlockingModel model_;
  FlockingState state_;
  StepResult result_;
  std::vector<int> neighbour_ids_;  ///< observed_neighbours of the current state
  BoxSpec observation_spec_;
  BoxSpec action_spec_;
  bool has_episode_ = false;
};

}  // namespace spa
