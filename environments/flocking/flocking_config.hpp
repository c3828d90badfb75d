#pragma once
// Every number of the flocking task (SPEC sections 1-5) as a documented default.
// Lengths are in units (1 unit = unit_px pixels) unless a field says otherwise; the env converts
// them to pixels once, when it is built from a validated config.

#include <cstdint>
#include <optional>

#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"

namespace spa {

enum class FlockCentre { kOthers, kAll };
enum class ProximityUnit { kPx, kUnits };
enum class ProximityPenalty { kEveryStep, kTerminalOnly };
/// How the env finds the agent pairs its close-range terms read (the crossing test, r_cross,
/// the k nearest neighbours): every pair, or the pairs of neighbouring cells of a grid. Both give
/// the same bits; auto takes the grid from kCellGridFrom agents on, where it is faster
/// (docs/env.md, "Pair search").
enum class PairSearch { kAuto, kAllPairs, kCellGrid };
/// How reset places the agents in the spawn disc (docs/env.md, "More agents"). whole_set draws
/// all n uniformly by area and redraws the whole set until every pair is spaced (uniform over
/// the spaced sets; the only method before 2026-12-24); its chance of a spaced set falls like
/// exp(-n^2 ...), so it cannot draw past a few dozen agents at the swarm density. sequential
/// places them one at a time, each redrawn until spaced from those placed (random sequential
/// adsorption): a few draws per agent at any n. auto: whole_set up to area_scaling_from agents,
/// sequential beyond.
enum class SpawnMethod { kAuto, kWholeSet, kSequential };
/// How an action u in [-1, 1]^d sets the force (SPEC 2 is polar; the other polar mappings keep
/// the paper's magnitude and angle with zero force away from a tanh saturation,
/// docs/spec-choices.md).
enum class ActionMode {
  kPolar,        ///< d = 2: F = (u0 + 1)/2 F_max, phi = u1 pi (u1 periodic)
  kCartesian,    ///< d = 2: F = (u0, u1) F_max, scaled back onto the disc |F| <= F_max
  kPolarAbs,     ///< d = 2: F = |u0| F_max, phi = u1 pi (u1 periodic)
  kPolarVector,  ///< d = 3: F = |u0| F_max, phi = atan2(u2, u1) (0 where u1 = u2 = 0)
};

struct FlockingConfig {
  // geometry (SPEC 1)
  int num_agents = 3;                  ///< n
  int num_obstacles = 10;              ///< m; the first ceil(m/2) are discs, the rest squares
  /// k: each agent observes its k nearest others, nearest first, each as (relative position over
  /// G, relative velocity over 2 v_max, 1), padded with zeros when fewer than k exist: an
  /// observation whose size does not depend on n (docs/env.md, "Neighbours"). 0, the default:
  /// every other agent's relative position, in index order (SPEC 3)
  int neighbours = 0;
  double unit_px = 20.0;               ///< pixels per unit
  /// G, side of the square map, units; auto: 36 (SPEC 1), times sqrt(n / area_scaling_from)
  /// beyond area_scaling_from agents
  std::optional<double> map_size;
  /// n_0: up to n_0 agents the auto lengths follow the paper's rules (G = 36, spawn radius n/2,
  /// d_arr = n, th_f = n/2); beyond, they are those of n_0 times sqrt(n / n_0): the n_0 arena
  /// magnified so that the area per agent stays (docs/env.md, "More agents")
  int area_scaling_from = 24;
  double agent_radius = 0.2;           ///< D_agent, units
  double agent_mass = 1.0;             ///< m
  double target_size = 0.15;           ///< D_target, side of the target square, units
  double target_inset = 1.0;           ///< distance of the target centre from its edge, units
  /// radius of the spawn disc, units; auto: n/2 (1.5 for the paper's n = 3, SPEC 1; the
  /// n-dependent rule and why: docs/env.md "More agents")
  std::optional<double> spawn_radius;
  double min_agent_spacing = 1.0;      ///< minimum pairwise centre distance at spawn, units
  double obstacle_size_min = 3.0;      ///< lower bound of a disc's diameter / a square's side, units
  double obstacle_size_max = 5.0;      ///< upper bound of a disc's diameter / a square's side, units
  double obstacle_spawn_clearance = 2.0;  ///< minimum gap between an obstacle and the spawn disc, units
  int obstacle_max_draws = 20000;      ///< centre draws per obstacle before the whole set restarts
  int obstacle_max_restarts = 1000;    ///< restarts of the whole obstacle set before reset throws
  int spawn_max_draws = 100000;        ///< redraws of the agent set (sequential: of one agent) before reset throws
  SpawnMethod spawn = SpawnMethod::kAuto;  ///< how the agents are placed; auto by n (SpawnMethod)

  // dynamics (SPEC 2)
  double max_accel = 0.5;              ///< a_max, units/step^2; F_max = agent_mass * max_accel
  double max_speed = 0.5;              ///< v_max, units/step
  double dt = 1.0;                     ///< time step, steps
  /// `polar_vector` by default: the paper's magnitude and angle, zero force at the centre of
  /// tanh and no wrap at +-pi; SPEC 2's `polar` with --preset literal; `cartesian` the default
  /// before (the evidence for each: docs/spec-choices.md). learner.angle_component must name
  /// the periodic component
  ActionMode action_mode = ActionMode::kPolarVector;

  // sensing (SPEC 3)
  int num_rays = 7;                    ///< rangefinders, symmetric about the heading
  double ray_spacing_deg = 30.0;       ///< angle between neighbouring rays, degrees
  double detect_range = 4.0;           ///< d_detect, units
  double heading_min_speed_px = 1e-6;  ///< below this speed (px/step) the heading points at the target
  FlockCentre flock_centre = FlockCentre::kOthers;  ///< `others` or `all` agents' mean centre
  /// `auto`, `all_pairs` or `cell_grid`: speed only, the same bits either way
  PairSearch pair_search = PairSearch::kAuto;

  // termination (SPEC 4)
  std::optional<double> arrival_distance;  ///< d_arr, units; auto: n (the paper's d_arr = n)
  int episode_steps = 100;             ///< T_episode, steps

  // reward (SPEC 5); each weight is divided by map_size: rho_trans = 0.25 means 0.25/G
  double rho_trans = 0.25;             ///< weight of r_trans (px), times 1/map_size
  double rho_flock = 0.5;              ///< weight of r_flock (px), times 1/map_size
  double rho_col = 40.0;               ///< weight of r_col (proximity_unit), times 1/map_size
  double rho_cross = 20.0;             ///< weight of r_cross (proximity_unit), times 1/map_size
  double rho_step = 1.0;               ///< weight of r_step (-1 per step), times 1/map_size
  double rho_stab = 1.0;               ///< weight of r_stab (units/step^2), times 1/map_size
  std::optional<double> flock_threshold;   ///< th_f, units; auto: n/2 (the paper's th_f = n/2)
  double collision_threshold = 0.5;    ///< th_col, units
  double crossing_threshold = 1.0;     ///< th_cross, units
  /// length unit of r_col and r_cross: `units` by default, SPEC 5's literal `px` with
  /// --preset literal (the evidence for the default: docs/spec-choices.md)
  ProximityUnit proximity_unit = ProximityUnit::kUnits;
  ProximityPenalty proximity_penalty = ProximityPenalty::kEveryStep;  ///< when r_col, r_cross are paid

  /// Throws std::invalid_argument naming the field, its value and what was expected. An agent
  /// set the spawn cannot draw (too many agents for the disc) is refused here, naming the fields.
  void validate() const;
  /// validate()'s last check: an area bound, then a probe reset of three fixed seeds, so that an
  /// obstacle set that cannot be placed is refused up front (exit 2), not at a reset mid-run.
  void validate_obstacle_layout() const;
  /// The reference table's rows of section "env": every field's key, unit, check and meaning,
  /// declared once in flocking_config.cpp (its FieldList), with this config's values.
  std::vector<FieldRow> fields() const;

  /// The value of each "auto" length for this num_agents (SPEC 1, 4, 5 tie them to n; beyond
  /// area_scaling_from agents they grow like sqrt(n) instead).
  double resolved_map_size() const { return map_size.value_or(kPaperMapSize * area_scale()); }
  double resolved_spawn_radius() const { return spawn_radius.value_or(0.5 * linear_n()); }
  double resolved_arrival_distance() const { return arrival_distance.value_or(linear_n()); }
  double resolved_flock_threshold() const { return flock_threshold.value_or(0.5 * linear_n()); }
  /// spawn with auto resolved: whole_set up to area_scaling_from agents, sequential beyond
  SpawnMethod resolved_spawn() const;
  /// sqrt(n / area_scaling_from) beyond area_scaling_from agents, else 1
  double area_scale() const;
  /// whether the env searches pairs with the cell grid (pair_search, auto resolved by n)
  bool uses_cell_grid() const;

  static constexpr double kPaperMapSize = 36.0;  ///< G of SPEC 1, units
  /// auto pair search takes the cell grid from this many agents (docs/env.md, "Pair search")
  static constexpr int kCellGridFrom = 64;
  /// A copy with every "auto" length replaced by its value (pair_search stays: it changes no
  /// number).
  FlockingConfig resolved() const;
  /// the n the paper's linear rules read: n itself up to area_scaling_from, then
  /// area_scaling_from * area_scale()
  double linear_n() const;

  /// Observation dimension per agent (FlockingLayout's): 2 + 2(n-1) + num_rays + 2, or
  /// 2 + 5k + num_rays + 2 under env.neighbours = k.
  int observation_dim() const;
  /// 3 for polar_vector's (magnitude, direction vector), else 2
  int action_dim() const { return action_mode == ActionMode::kPolarVector ? 3 : 2; }
  /// the periodic action component (the tanh angle of polar and polar_abs), or -1
  int angle_component() const {
    return action_mode == ActionMode::kPolar || action_mode == ActionMode::kPolarAbs ? 1 : -1;
  }
};

/// JSON round trip; from_json rejects unknown keys and wrong types (section name "env").
void to_json(Json& j, const FlockingConfig& c);
void from_json(const Json& j, FlockingConfig& c);

}  // namespace spa
