#pragma once
// The flocking task split the MuJoCo way: FlockingModel is constant (every config number turned
// into pixels once, from a validated FlockingConfig), FlockingState is the mutable plain data of
// one episode. Stepping is a function of (model, state, actions), see flocking_env.hpp.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "spa/core/types.hpp"
#include "spa/flocking/flocking_config.hpp"
#include "spa/flocking/flocking_spec.hpp"

namespace spa {

/// Constants of the task in px (lengths), px/step (speeds), px/step^2 (accelerations).
struct FlockingModel {
  int num_agents = 0;
  int num_discs = 0;            ///< ceil(m/2) disc obstacles
  int num_squares = 0;          ///< floor(m/2) square obstacles
  double unit = 0.0;            ///< px per unit
  double map = 0.0;             ///< side of the map, px
  double agent_radius = 0.0;    ///< px
  double agent_mass = 0.0;
  double target_half = 0.0;     ///< half side of the target square, px
  double target_inset = 0.0;    ///< px from the edge to the target centre; also the along-edge margin
  double spawn_radius = 0.0;    ///< disc of the agents' centres, px
  double spawn_body_radius = 0.0;  ///< spawn_radius + agent_radius: the disc the agents' bodies cover, px
  double min_agent_spacing = 0.0;  ///< px
  double obstacle_size_min = 0.0;  ///< px (diameter or side)
  double obstacle_size_max = 0.0;  ///< px
  double obstacle_spawn_clearance = 0.0;  ///< px
  int obstacle_max_draws = 0;
  int obstacle_max_restarts = 0;
  int spawn_max_draws = 0;
  bool spawn_sequential = false;  ///< env.spawn resolved: place agents one by one

  double max_force = 0.0;       ///< F_max = mass * a_max, mass px/step^2
  double max_speed = 0.0;       ///< px/step
  double dt = 1.0;
  ActionMode action_mode = ActionMode::kPolar;
  int action_dim = 2;

  int num_rays = 0;
  std::vector<double> ray_cos;  ///< [num_rays], cos of each ray's angle from the heading
  std::vector<double> ray_sin;  ///< [num_rays]
  double detect_range = 0.0;    ///< px
  double heading_min_speed = 0.0;  ///< px/step
  FlockCentre flock_centre = FlockCentre::kOthers;

  double arrival_distance = 0.0;  ///< px
  int episode_steps = 0;

  /// rho_k / map_size, the factor of each term in the reward, indexed by RewardTerm.
  double weight[kNumRewardTerms] = {};
  double flock_threshold = 0.0;      ///< px
  double collision_threshold = 0.0;  ///< px
  double crossing_threshold = 0.0;   ///< px
  double proximity_scale = 1.0;      ///< multiplies r_col and r_cross: 1 for px, 1/unit for units
  ProximityPenalty proximity_penalty = ProximityPenalty::kEveryStep;

  int obs_dim = 0;
  int obs_others = 0;           ///< column of the first other-agent entry
  int neighbours = 0;           ///< env.neighbours (0: every other agent in index order)
  bool cell_grid = false;       ///< pairs found by a CellGrid, not all pairs (env.pair_search)
  /// px, the farthest a pair term reads (th_cross, 2 agent radii), slightly widened: the grid's
  /// smallest cell, so that a pair either term can count is always a candidate
  double pair_reach = 0.0;
  int obs_rays = 0;             ///< column of the first rangefinder
  int obs_velocity = 0;         ///< column of the velocity

  /// Validates the config and converts it.
  static FlockingModel from_config(const FlockingConfig& config);
  /// Converts a config whose fields FlockingConfig::validate has already checked (its obstacle
  /// probe resets a model before the whole validation has returned).
  static FlockingModel from_checked_config(const FlockingConfig& config);
};

/// One episode's mutable state. Rows are agents (or obstacles); columns are x, y in px with the
/// origin at a map corner and y up.
struct FlockingState {
  std::uint64_t seed = 0;              ///< the seed reset drew this episode from
  Eigen::ArrayX2d positions;           ///< [n, 2] agent centres, px
  Eigen::ArrayX2d velocities;          ///< [n, 2] px/step
  Eigen::Vector2d target = Eigen::Vector2d::Zero();        ///< target centre, px
  Eigen::Vector2d spawn_centre = Eigen::Vector2d::Zero();  ///< centre of the spawn disc, px
  Eigen::ArrayX2d disc_centres;        ///< [num_discs, 2] px
  Eigen::ArrayXd disc_radii;           ///< [num_discs] px
  Eigen::ArrayX2d square_centres;      ///< [num_squares, 2] px
  Eigen::ArrayXd square_half_sides;    ///< [num_squares] px
  int t = 0;                           ///< steps taken in this episode
  Outcome outcome = Outcome::kRunning;
  Eigen::ArrayXd prev_target_distance; ///< [n] d_tar before the next move, px
  Eigen::ArrayXd prev_flock_distance;  ///< [n] d_f before the next move, px
};

}  // namespace spa
