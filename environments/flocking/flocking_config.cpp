#include "spa/flocking/flocking_config.hpp"

#include "spa/core/config_fields.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "spa/core/rng.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/flocking/flocking_layout.hpp"

namespace spa {

namespace {

// namespace-scope initializer lists keep their backing arrays for the whole program
const std::initializer_list<std::pair<const char*, FlockCentre>> kFlockCentreNames = {
    {"others", FlockCentre::kOthers}, {"all", FlockCentre::kAll}};
const std::initializer_list<std::pair<const char*, ProximityUnit>> kProximityUnitNames = {
    {"px", ProximityUnit::kPx}, {"units", ProximityUnit::kUnits}};
const std::initializer_list<std::pair<const char*, ProximityPenalty>> kProximityPenaltyNames = {
    {"every_step", ProximityPenalty::kEveryStep}, {"terminal_only", ProximityPenalty::kTerminalOnly}};

const std::initializer_list<std::pair<const char*, ActionMode>> kActionModeNames = {
    {"polar", ActionMode::kPolar},
    {"cartesian", ActionMode::kCartesian},
    {"polar_abs", ActionMode::kPolarAbs},
    {"polar_vector", ActionMode::kPolarVector}};

const std::initializer_list<std::pair<const char*, SpawnMethod>> kSpawnNames = {
    {"auto", SpawnMethod::kAuto}, {"whole_set", SpawnMethod::kWholeSet}, {"sequential", SpawnMethod::kSequential}};
const std::initializer_list<std::pair<const char*, PairSearch>> kPairSearchNames = {
    {"auto", PairSearch::kAuto}, {"all_pairs", PairSearch::kAllPairs}, {"cell_grid", PairSearch::kCellGrid}};

constexpr double kPi = 3.14159265358979323846;

bool positive(double x) { return std::isfinite(x) && x > 0.0; }
bool non_negative(double x) { return std::isfinite(x) && x >= 0.0; }
bool at_least_one(double x) { return x >= 1; }
bool neighbour_count(double x) { return x >= 0 && x <= 1024; }

// the wordings of the messages, unit by unit
constexpr FieldCheck kPositiveUnits{positive, "a finite number > 0 (units)"};
constexpr FieldCheck kNonNegativeUnits{non_negative, "a finite number >= 0 (units)"};
constexpr FieldCheck kAtLeastOne{at_least_one, ">= 1"};

}  // namespace

// every field once: its key, unit, help and own check (core/config_fields.hpp); the checks that
// read several fields (the target inside the map, the rays within a turn, the spawn draw, the
// obstacle layout) and those of the auto lengths once resolved are in validate()
template <>
struct FieldList<FlockingConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    // geometry (SPEC 1)
    visit(Field{"num_agents", "", "n", {at_least_one, ">= 1"}}, c.num_agents);
    visit(Field{"num_obstacles", "", "m; the first ceil(m/2) are discs, the rest squares",
                {[](double x) { return x >= 0; }, ">= 0"}},
          c.num_obstacles);
    visit(Field{"neighbours", "",
                "k: each agent observes its k nearest others (position, velocity, presence); 0: every other agent, in "
                "index order (SPEC 3)",
                {neighbour_count, "0 (every other agent, in index order) or a count of nearest neighbours in [1, 1024]"}},
          c.neighbours);
    visit(Field{"unit_px", "px", "pixels per unit", kPositive}, c.unit_px);
    visit(Field{"map_size", "units", "G, side of the square map; auto: 36 (SPEC 1), times sqrt(n / area_scaling_from) beyond",
                kPositiveUnits},
          c.map_size);
    visit(Field{"area_scaling_from", "agents", "n_0: beyond it the auto lengths grow like sqrt(n) (docs/env.md)",
                {at_least_one, ">= 1 (agents)"}},
          c.area_scaling_from);
    visit(Field{"agent_radius", "units", "D_agent", kPositiveUnits}, c.agent_radius);
    visit(Field{"agent_mass", "", "m", kPositive}, c.agent_mass);
    visit(Field{"target_size", "units", "D_target, side of the target square", kPositiveUnits}, c.target_size);
    visit(Field{"target_inset", "units", "distance of the target centre from its edge, in [target_size / 2, map_size / 2]",
                kAnyValue},
          c.target_inset);
    visit(Field{"spawn_radius", "units", "radius of the spawn disc; auto: n/2 (1.5 at n = 3, SPEC 1)", kNonNegativeUnits},
          c.spawn_radius);
    visit(Field{"min_agent_spacing", "units", "minimum pairwise centre distance at spawn", kNonNegativeUnits},
          c.min_agent_spacing);
    visit(Field{"obstacle_size_min", "units", "lower bound of a disc's diameter / a square's side", kPositiveUnits},
          c.obstacle_size_min);
    visit(Field{"obstacle_size_max", "units", "upper bound of a disc's diameter / a square's side", kAnyValue},
          c.obstacle_size_max);
    visit(Field{"obstacle_spawn_clearance", "units", "minimum gap between an obstacle and the spawn disc", kNonNegativeUnits},
          c.obstacle_spawn_clearance);
    visit(Field{"obstacle_max_draws", "", "centre draws per obstacle before the whole set restarts", kAtLeastOne},
          c.obstacle_max_draws);
    visit(Field{"obstacle_max_restarts", "", "restarts of the whole obstacle set before reset throws", kAtLeastOne},
          c.obstacle_max_restarts);
    visit(Field{"spawn_max_draws", "", "redraws of the agent set (sequential: of one agent) before reset throws",
                kAtLeastOne},
          c.spawn_max_draws);
    visit(Field{"spawn", "", "how the agents are placed: whole_set, sequential, or auto (whole_set up to n_0)", kAnyValue},
          enum_ref(c.spawn, kSpawnNames));
    // dynamics (SPEC 2)
    visit(Field{"max_accel", "units/step^2", "a_max; F_max = agent_mass * max_accel",
                {positive, "a finite number > 0 (units/step^2)"}},
          c.max_accel);
    visit(Field{"max_speed", "units/step", "v_max", {positive, "a finite number > 0 (units/step)"}}, c.max_speed);
    visit(Field{"dt", "steps", "time step", {positive, "a finite number > 0 (steps)"}}, c.dt);
    visit(Field{"action_mode", "",
                "how u in [-1, 1]^d sets the force: polar_vector (default), polar (SPEC 2), polar_abs, cartesian",
                kAnyValue},
          enum_ref(c.action_mode, kActionModeNames));
    // sensing (SPEC 3)
    visit(Field{"num_rays", "", "rangefinders, symmetric about the heading", kAtLeastOne}, c.num_rays);
    visit(Field{"ray_spacing_deg", "degrees", "angle between neighbouring rays, in [0, 360 / (num_rays - 1)]", kAnyValue},
          c.ray_spacing_deg);
    visit(Field{"detect_range", "units", "d_detect", kPositiveUnits}, c.detect_range);
    visit(Field{"heading_min_speed_px", "px/step", "below this speed the heading points at the target",
                {non_negative, "a finite number >= 0 (px/step)"}},
          c.heading_min_speed_px);
    visit(Field{"flock_centre", "", "others or all agents' mean centre in r_flock", kAnyValue},
          enum_ref(c.flock_centre, kFlockCentreNames));
    visit(Field{"pair_search", "", "auto, all_pairs or cell_grid: speed only, the same bits either way", kAnyValue},
          enum_ref(c.pair_search, kPairSearchNames));
    // termination (SPEC 4)
    visit(Field{"arrival_distance", "units", "d_arr; auto: n (the paper's d_arr = n)",
                {positive, "a finite number > 0 (units; auto: env.num_agents)"}},
          c.arrival_distance);
    visit(Field{"episode_steps", "steps", "T_episode", kAtLeastOne}, c.episode_steps);
    // reward (SPEC 5); each weight is divided by map_size
    visit(Field{"rho_trans", "", "weight of r_trans (px), times 1/map_size", kNonNegative}, c.rho_trans);
    visit(Field{"rho_flock", "", "weight of r_flock (px), times 1/map_size", kNonNegative}, c.rho_flock);
    visit(Field{"rho_col", "", "weight of r_col (proximity_unit), times 1/map_size", kNonNegative}, c.rho_col);
    visit(Field{"rho_cross", "", "weight of r_cross (proximity_unit), times 1/map_size", kNonNegative}, c.rho_cross);
    visit(Field{"rho_step", "", "weight of r_step (-1 per step), times 1/map_size", kNonNegative}, c.rho_step);
    visit(Field{"rho_stab", "", "weight of r_stab (units/step^2), times 1/map_size", kNonNegative}, c.rho_stab);
    visit(Field{"flock_threshold", "units", "th_f; auto: n/2 (the paper's th_f = n/2)",
                {non_negative, "a finite number >= 0 (units; auto: env.num_agents / 2)"}},
          c.flock_threshold);
    visit(Field{"collision_threshold", "units", "th_col, in [0, detect_range]", kAnyValue}, c.collision_threshold);
    visit(Field{"crossing_threshold", "units", "th_cross", kNonNegativeUnits}, c.crossing_threshold);
    visit(Field{"proximity_unit", "", "length unit of r_col and r_cross: units (default) or px (SPEC 5 literal)",
                kAnyValue},
          enum_ref(c.proximity_unit, kProximityUnitNames));
    visit(Field{"proximity_penalty", "", "when r_col and r_cross are paid: every_step or terminal_only", kAnyValue},
          enum_ref(c.proximity_penalty, kProximityPenaltyNames));
  }
};

std::vector<FieldRow> FlockingConfig::fields() const { return field_rows(*this, "env"); }

void FlockingConfig::validate() const {
  check_fields(*this, "env");
  // geometry
  const double map_size = resolved_map_size();
  require(positive(map_size), "env.map_size", map_size, "a finite number > 0 (units)");
  require(target_size <= map_size, "env.target_size", target_size,
          "<= env.map_size = " + std::to_string(map_size));
  require(std::isfinite(target_inset) && target_inset >= 0.5 * target_size &&
              target_inset <= 0.5 * map_size,
          "env.target_inset", target_inset,
          "in [env.target_size / 2, env.map_size / 2] so that the target lies inside the map");
  const double spawn_r = resolved_spawn_radius();
  require(non_negative(spawn_r), "env.spawn_radius", spawn_r, "a finite number >= 0 (units)");
  require(2.0 * (spawn_r + agent_radius) <= map_size, "env.spawn_radius", spawn_r,
          "2 * (env.spawn_radius + env.agent_radius) <= env.map_size so that the spawn disc fits in "
          "the map (auto: env.num_agents / 2 units, sqrt(n / env.area_scaling_from) times that of "
          "env.area_scaling_from agents beyond)");
  if (num_agents >= 2) {
    // necessary conditions first: two points of a disc are at most a diameter apart, and discs of
    // radius spacing/2 around the agents cannot cover more than the grown spawn disc
    require(min_agent_spacing <= 2.0 * spawn_r, "env.min_agent_spacing", min_agent_spacing,
            "<= 2 * env.spawn_radius when env.num_agents >= 2");
    const double half = 0.5 * min_agent_spacing;
    require(num_agents * half * half <= (spawn_r + half) * (spawn_r + half),
            "env.min_agent_spacing", min_agent_spacing,
            "small enough that env.num_agents agents fit in the spawn disc");
    // then what reset does, on fixed seeds, so that a spawn that cannot be drawn is refused
    // here (exit 2) and not at a reset mid-run
    Rng rng(0x5ba3);
    Eigen::ArrayX2d positions(num_agents, 2);
    const double spacing2 = min_agent_spacing * min_agent_spacing;
    std::ostringstream msg;
    msg << "invalid env.num_agents = " << num_agents << " with env.spawn_radius = " << spawn_r
        << " units and env.min_agent_spacing = " << min_agent_spacing << " units: expected ";
    if (resolved_spawn() == SpawnMethod::kWholeSet) {
      // whole sets until one is spaced: refused unless env.spawn_max_draws draws find kSpacedSets
      // of them, so that a reset fails with probability about e^-kSpacedSets; feasible configs
      // stop after a few draws
      constexpr int kSpacedSets = 20;
      int spaced = 0, draws = 0;
      for (; draws < spawn_max_draws && spaced < kSpacedSets; ++draws)
        spaced += draw_agent_set(rng, Eigen::Vector2d::Zero(), spawn_r, spacing2, positions);
      if (spaced < kSpacedSets) {
        msg << "at least " << kSpacedSets << " spaced agent sets in env.spawn_max_draws = " << spawn_max_draws
            << " random draws of env.spawn = whole_set, found " << spaced
            << "; set env.spawn = sequential (auto takes it beyond env.area_scaling_from agents), raise "
               "env.spawn_radius (auto: env.num_agents / 2 units) or env.spawn_max_draws, or lower "
               "env.min_agent_spacing";
        throw std::invalid_argument(msg.str());
      }
    } else {
      // agent by agent: refused unless kProbes whole placements succeed
      constexpr int kProbes = 5;
      for (int probe = 0; probe < kProbes; ++probe)
        if (!place_agents_sequentially(rng, Eigen::Vector2d::Zero(), spawn_r, spacing2, spawn_max_draws,
                                       positions)) {
          msg << "env.spawn = sequential to place every agent within env.spawn_max_draws = " << spawn_max_draws
              << " draws each, and probe " << probe + 1 << " of " << kProbes
              << " did not; raise env.spawn_radius (auto: env.num_agents / 2 units, sqrt(n / "
                 "env.area_scaling_from) times that of env.area_scaling_from agents beyond) or "
                 "env.spawn_max_draws, or lower env.min_agent_spacing";
          throw std::invalid_argument(msg.str());
        }
    }
  }
  require(std::isfinite(obstacle_size_max) && obstacle_size_max >= obstacle_size_min,
          "env.obstacle_size_max", obstacle_size_max,
          ">= env.obstacle_size_min = " + std::to_string(obstacle_size_min));
  require(obstacle_size_max <= map_size, "env.obstacle_size_max", obstacle_size_max,
          "<= env.map_size so that an obstacle fits in the map");

  // sensing
  require(non_negative(ray_spacing_deg) && (num_rays - 1) * ray_spacing_deg <= 360.0,
          "env.ray_spacing_deg", ray_spacing_deg,
          "in [0, 360 / (env.num_rays - 1)] degrees so that the rays span at most a full turn");
  require(flock_centre == FlockCentre::kOthers || flock_centre == FlockCentre::kAll,
          "env.flock_centre", static_cast<int>(flock_centre), "others | all");

  // termination
  require(positive(resolved_arrival_distance()), "env.arrival_distance",
          resolved_arrival_distance(), "a finite number > 0 (units; auto: env.num_agents)");

  // reward
  require(non_negative(resolved_flock_threshold()), "env.flock_threshold",
          resolved_flock_threshold(), "a finite number >= 0 (units; auto: env.num_agents / 2)");
  // readings are capped at detect_range, so a larger threshold would penalise every step
  require(non_negative(collision_threshold) && collision_threshold <= detect_range,
          "env.collision_threshold", collision_threshold,
          "in [0, env.detect_range] (units)");
  require(action_mode == ActionMode::kPolar || action_mode == ActionMode::kCartesian ||
              action_mode == ActionMode::kPolarAbs || action_mode == ActionMode::kPolarVector,
          "env.action_mode", static_cast<int>(action_mode),
          "polar | cartesian | polar_abs | polar_vector");
  require(proximity_unit == ProximityUnit::kPx || proximity_unit == ProximityUnit::kUnits,
          "env.proximity_unit", static_cast<int>(proximity_unit), "px | units");
  require(proximity_penalty == ProximityPenalty::kEveryStep ||
              proximity_penalty == ProximityPenalty::kTerminalOnly,
          "env.proximity_penalty", static_cast<int>(proximity_penalty),
          "every_step | terminal_only");

  validate_obstacle_layout();
}

void FlockingConfig::validate_obstacle_layout() const {
  if (num_obstacles == 0) return;
  // necessary first: at their smallest the obstacles and the spawn disc's bodies must fit in the
  // map side by side (SPEC 1: discs first, ceil(m / 2) of them, then squares)
  const int discs = (num_obstacles + 1) / 2, squares = num_obstacles / 2;
  const double s = obstacle_size_min, body = resolved_spawn_radius() + agent_radius;
  const double least = discs * kPi * 0.25 * s * s + squares * s * s;
  const double map_size = resolved_map_size();
  const double room = map_size * map_size - kPi * body * body;
  if (least > room) {
    std::ostringstream msg;
    msg << "invalid env.num_obstacles = " << num_obstacles << " with env.obstacle_size_min = " << s
        << " units: " << discs << " discs and " << squares << " squares cover at least " << least
        << " units^2, expected at most the " << room << " units^2 of the " << map_size
        << "-unit map (env.map_size) beside the spawn disc; lower env.num_obstacles or "
           "env.obstacle_size_min, or raise env.map_size";
    throw std::invalid_argument(msg.str());
  }
  // then what reset does, for a few fixed seeds outside every training and evaluation range: a
  // layout that these cannot place would fail some episode's reset mid-run
  const FlockingModel model = FlockingModel::from_checked_config(*this);
  FlockingState state;
  for (const std::uint64_t seed : {0x0b57ac1eULL, 0x0b57ac1fULL, 0x0b57ac20ULL}) {
    try {
      reset_state(model, seed, state);
    } catch (const std::runtime_error& e) {
      std::ostringstream msg;
      msg << "invalid env.num_obstacles = " << num_obstacles << " (obstacle sizes " << obstacle_size_min << " to "
          << obstacle_size_max << " units, env.obstacle_spawn_clearance = " << obstacle_spawn_clearance
          << ", env.map_size = " << map_size << "): a probe reset could not place them (" << e.what()
          << "); lower env.num_obstacles or env.obstacle_size_max, or raise env.map_size, "
             "env.obstacle_max_draws or env.obstacle_max_restarts";
      throw std::invalid_argument(msg.str());
    }
  }
}

int FlockingConfig::observation_dim() const { return FlockingLayout(*this).observation_dim(); }

double FlockingConfig::area_scale() const {
  return num_agents > area_scaling_from
             ? std::sqrt(static_cast<double>(num_agents) / area_scaling_from)
             : 1.0;
}

double FlockingConfig::linear_n() const {
  return num_agents > area_scaling_from ? area_scaling_from * area_scale()
                                        : static_cast<double>(num_agents);
}

bool FlockingConfig::uses_cell_grid() const {
  return pair_search == PairSearch::kCellGrid ||
         (pair_search == PairSearch::kAuto && num_agents >= kCellGridFrom);
}

FlockingConfig FlockingConfig::resolved() const {
  FlockingConfig c = *this;
  c.map_size = resolved_map_size();
  c.spawn_radius = resolved_spawn_radius();
  c.arrival_distance = resolved_arrival_distance();
  c.flock_threshold = resolved_flock_threshold();
  c.spawn = resolved_spawn();
  return c;
}

SpawnMethod FlockingConfig::resolved_spawn() const {
  if (spawn != SpawnMethod::kAuto) return spawn;
  return num_agents <= area_scaling_from ? SpawnMethod::kWholeSet : SpawnMethod::kSequential;
}

void to_json(Json& j, const FlockingConfig& c) { write_fields(c, j); }

void from_json(const Json& j, FlockingConfig& c) { read_fields(j, c, "env"); }

}  // namespace spa
