#pragma once
// Every number of MPE2's simple_spread_v3 (cooperative navigation) as a documented default, ported
// from MPE2 commit dbd68d2: the world's physics (mpe2/_mpe_utils/core.py, World and Agent), the
// continuous action rule and the reward mix (_mpe_utils/simple_env.py) and the scenario's sizes,
// draws, reward and observation (simple_spread/simple_spread.py). Lengths are in MPE's world
// units and times in its time units (a step is dt of them): MPE2 gives neither a physical unit
// (docs/envs.md, "MPE's simple_spread").

#include <optional>

#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"

namespace spa {

struct MpeSpreadConfig {
  // the task (simple_spread_v3's arguments)
  int num_agents = 3;                      ///< N
  /// landmarks; auto: num_agents (MPE2 always makes N; another count is ours)
  std::optional<int> num_landmarks;
  /// weight of the local (collision) reward; the global (coverage) reward weighs 1 - local_ratio
  double local_ratio = 0.5;
  int max_cycles = 25;                     ///< steps per episode; then it is truncated
  /// MPE2's terminate_on_success: the episode terminates (no bootstrap) on the first step before
  /// max_cycles at which every landmark is covered (coverage_threshold)
  bool terminate_on_success = false;
  /// false: MPE2's curriculum stage 0, the local reward is 0 (collisions are still counted in
  /// the info); true: stage 1, MPE2's default without a curriculum
  bool collision_penalty = true;

  // partial observability (MPE2's num_agent_neighbors / num_landmark_neighbors; 0 is its None)
  /// 0: every other agent in index order; k: the k nearest others, nearest first (ties by
  /// index), zero-padded to k records; the communication slots follow the same agents
  int num_agent_neighbors = 0;
  /// 0: every landmark in index order; k: the k nearest, nearest first, zero-padded to k
  int num_landmark_neighbors = 0;
  /// ours, not MPE2's: under num_agent_neighbors = k each of the k other-agent records ends with
  /// a presence flag (1 an agent, 0 padding) and the observation declares them a set of k members
  /// (Slice::members) whose occupants MultiAgentEnv::observed_neighbours reports
  bool others_as_set = false;

  // physics (core.py's World and Entity defaults, simple_env.py's sensitivity, the scenario's
  // agent size)
  double dt = 0.1;                  ///< time step, time units
  double damping = 0.25;            ///< fraction of the velocity lost each step, in [0, 1]
  double agent_mass = 1.0;          ///< mass of an agent
  /// force per unit of action difference: MPE2's agent.accel is None, so simple_env's 5
  double sensitivity = 5.0;
  double agent_size = 0.15;         ///< agent radius, units (centres collide closer than 2x this)
  double contact_force = 100.0;     ///< contact stiffness, force per unit of (soft) penetration
  double contact_margin = 1e-3;     ///< width of the contact's softplus, units
  /// speed limit, units per time unit, applied after the velocity update; 0: none (MPE2's
  /// max_speed None, as simple_spread has it)
  double max_speed = 0.0;
  /// agents and landmarks are drawn uniform in [-h, h)^2, units (reset_world's uniform(-1, +1))
  double spawn_half_size = 1.0;
  /// a landmark is covered when some agent's centre is closer than this, units (MPE2's
  /// CAPTURE_RADIUS and benchmark_data's occupied threshold)
  double coverage_threshold = 0.1;

  /// The reference table's rows of section "env" (declared in mpe_spread_config.cpp).
  std::vector<FieldRow> fields() const;
  /// Throws std::invalid_argument naming the field, its value and what was expected.
  void validate() const;

  int resolved_num_landmarks() const { return num_landmarks.value_or(num_agents); }
  /// A copy with num_landmarks' "auto" replaced by its value.
  MpeSpreadConfig resolved() const;
  /// other-agent records in an observation: num_agents - 1, or num_agent_neighbors
  int observed_agents() const { return num_agent_neighbors > 0 ? num_agent_neighbors : num_agents - 1; }
  /// landmark records in an observation: the landmarks, or num_landmark_neighbors
  int observed_landmarks() const {
    return num_landmark_neighbors > 0 ? num_landmark_neighbors : resolved_num_landmarks();
  }
  /// values per other-agent record: 2 (its relative position), 3 with others_as_set's flag
  int other_record_size() const { return others_as_set ? 3 : 2; }
  /// 4 + 2 observed landmarks + (other_record_size + 2) observed agents (self velocity and
  /// position, landmarks, others, their communication)
  int observation_dim() const;

  static constexpr int kActionDim = 5;  ///< (no_action, move_left, move_right, move_down, move_up)
  static constexpr int kCommDim = 2;    ///< MPE2's world.dim_c: zeros, every agent is silent
  static constexpr int kMaxNeighbors = 1024;  ///< bound of num_agent/landmark_neighbors
  static constexpr int kMaxEntities = 1024;   ///< bound of num_agents and num_landmarks
};

/// JSON round trip; from_json rejects unknown keys and wrong types (section name "env").
void to_json(Json& j, const MpeSpreadConfig& c);
void from_json(const Json& j, MpeSpreadConfig& c);

}  // namespace spa
