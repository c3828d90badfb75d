#include "flocking/flocking_config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/rng.hpp"
#include "flocking/flocking_env.hpp"
#include "flocking/flocking_layout.hpp"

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

}  // namespace

void FlockingConfig::validate() const {
  // geometry
  require(num_agents >= 1, "env.num_agents", num_agents, ">= 1");
  require(num_obstacles >= 0, "env.num_obstacles", num_obstacles, ">= 0");
  require(neighbours >= 0 && neighbours <= 1024, "env.neighbours", neighbours,
          "0 (every other agent, in index order) or a count of nearest neighbours in [1, 1024]");
  require(positive(unit_px), "env.unit_px", unit_px, "a finite number > 0");
  require(area_scaling_from >= 1, "env.area_scaling_from", area_scaling_from, ">= 1 (agents)");
  const double map_size = resolved_map_size();
  require(positive(map_size), "env.map_size", map_size, "a finite number > 0 (units)");
  require(positive(agent_radius), "env.agent_radius", agent_radius, "a finite number > 0 (units)");
  require(positive(agent_mass), "env.agent_mass", agent_mass, "a finite number > 0");
  require(positive(target_size), "env.target_size", target_size, "a finite number > 0 (units)");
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
  require(non_negative(min_agent_spacing), "env.min_agent_spacing", min_agent_spacing,
          "a finite number >= 0 (units)");
  require(spawn_max_draws >= 1, "env.spawn_max_draws", spawn_max_draws, ">= 1");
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
  require(positive(obstacle_size_min), "env.obstacle_size_min", obstacle_size_min,
          "a finite number > 0 (units)");
  require(std::isfinite(obstacle_size_max) && obstacle_size_max >= obstacle_size_min,
          "env.obstacle_size_max", obstacle_size_max,
          ">= env.obstacle_size_min = " + std::to_string(obstacle_size_min));
  require(obstacle_size_max <= map_size, "env.obstacle_size_max", obstacle_size_max,
          "<= env.map_size so that an obstacle fits in the map");
  require(non_negative(obstacle_spawn_clearance), "env.obstacle_spawn_clearance",
          obstacle_spawn_clearance, "a finite number >= 0 (units)");
  require(obstacle_max_draws >= 1, "env.obstacle_max_draws", obstacle_max_draws, ">= 1");
  require(obstacle_max_restarts >= 1, "env.obstacle_max_restarts", obstacle_max_restarts, ">= 1");

  // dynamics
  require(positive(max_accel), "env.max_accel", max_accel, "a finite number > 0 (units/step^2)");
  require(positive(max_speed), "env.max_speed", max_speed, "a finite number > 0 (units/step)");
  require(positive(dt), "env.dt", dt, "a finite number > 0 (steps)");

  // sensing
  require(num_rays >= 1, "env.num_rays", num_rays, ">= 1");
  require(non_negative(ray_spacing_deg) && (num_rays - 1) * ray_spacing_deg <= 360.0,
          "env.ray_spacing_deg", ray_spacing_deg,
          "in [0, 360 / (env.num_rays - 1)] degrees so that the rays span at most a full turn");
  require(positive(detect_range), "env.detect_range", detect_range, "a finite number > 0 (units)");
  require(non_negative(heading_min_speed_px), "env.heading_min_speed_px", heading_min_speed_px,
          "a finite number >= 0 (px/step)");
  require(flock_centre == FlockCentre::kOthers || flock_centre == FlockCentre::kAll,
          "env.flock_centre", static_cast<int>(flock_centre), "others | all");

  // termination
  require(positive(resolved_arrival_distance()), "env.arrival_distance",
          resolved_arrival_distance(), "a finite number > 0 (units; auto: env.num_agents)");
  require(episode_steps >= 1, "env.episode_steps", episode_steps, ">= 1");

  // reward
  require(non_negative(rho_trans), "env.rho_trans", rho_trans, "a finite number >= 0");
  require(non_negative(rho_flock), "env.rho_flock", rho_flock, "a finite number >= 0");
  require(non_negative(rho_col), "env.rho_col", rho_col, "a finite number >= 0");
  require(non_negative(rho_cross), "env.rho_cross", rho_cross, "a finite number >= 0");
  require(non_negative(rho_step), "env.rho_step", rho_step, "a finite number >= 0");
  require(non_negative(rho_stab), "env.rho_stab", rho_stab, "a finite number >= 0");
  require(non_negative(resolved_flock_threshold()), "env.flock_threshold",
          resolved_flock_threshold(), "a finite number >= 0 (units; auto: env.num_agents / 2)");
  // readings are capped at detect_range, so a larger threshold would penalise every step
  require(non_negative(collision_threshold) && collision_threshold <= detect_range,
          "env.collision_threshold", collision_threshold,
          "in [0, env.detect_range] (units)");
  require(non_negative(crossing_threshold), "env.crossing_threshold", crossing_threshold,
          "a finite number >= 0 (units)");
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

void to_json(Json& j, const FlockingConfig& c) {
  j = Json{
      {"num_agents", c.num_agents},
      {"num_obstacles", c.num_obstacles},
      {"neighbours", c.neighbours},
      {"unit_px", c.unit_px},
      {"map_size", auto_json(c.map_size)},
      {"area_scaling_from", c.area_scaling_from},
      {"agent_radius", c.agent_radius},
      {"agent_mass", c.agent_mass},
      {"target_size", c.target_size},
      {"target_inset", c.target_inset},
      {"spawn_radius", auto_json(c.spawn_radius)},
      {"min_agent_spacing", c.min_agent_spacing},
      {"obstacle_size_min", c.obstacle_size_min},
      {"obstacle_size_max", c.obstacle_size_max},
      {"obstacle_spawn_clearance", c.obstacle_spawn_clearance},
      {"obstacle_max_draws", c.obstacle_max_draws},
      {"obstacle_max_restarts", c.obstacle_max_restarts},
      {"spawn_max_draws", c.spawn_max_draws},
      {"spawn", enum_name(c.spawn, kSpawnNames)},
      {"max_accel", c.max_accel},
      {"max_speed", c.max_speed},
      {"dt", c.dt},
      {"action_mode", enum_name(c.action_mode, kActionModeNames)},
      {"num_rays", c.num_rays},
      {"ray_spacing_deg", c.ray_spacing_deg},
      {"detect_range", c.detect_range},
      {"heading_min_speed_px", c.heading_min_speed_px},
      {"flock_centre", enum_name(c.flock_centre, kFlockCentreNames)},
      {"pair_search", enum_name(c.pair_search, kPairSearchNames)},
      {"arrival_distance", auto_json(c.arrival_distance)},
      {"episode_steps", c.episode_steps},
      {"rho_trans", c.rho_trans},
      {"rho_flock", c.rho_flock},
      {"rho_col", c.rho_col},
      {"rho_cross", c.rho_cross},
      {"rho_step", c.rho_step},
      {"rho_stab", c.rho_stab},
      {"flock_threshold", auto_json(c.flock_threshold)},
      {"collision_threshold", c.collision_threshold},
      {"crossing_threshold", c.crossing_threshold},
      {"proximity_unit", enum_name(c.proximity_unit, kProximityUnitNames)},
      {"proximity_penalty", enum_name(c.proximity_penalty, kProximityPenaltyNames)},
  };
}

void from_json(const Json& j, FlockingConfig& c) {
  ConfigReader r(j, "env");
  r.field("num_agents", c.num_agents)
      .field("num_obstacles", c.num_obstacles)
      .field("neighbours", c.neighbours)
      .field("unit_px", c.unit_px)
      .auto_field("map_size", c.map_size)
      .field("area_scaling_from", c.area_scaling_from)
      .field("agent_radius", c.agent_radius)
      .field("agent_mass", c.agent_mass)
      .field("target_size", c.target_size)
      .field("target_inset", c.target_inset)
      .auto_field("spawn_radius", c.spawn_radius)
      .field("min_agent_spacing", c.min_agent_spacing)
      .field("obstacle_size_min", c.obstacle_size_min)
      .field("obstacle_size_max", c.obstacle_size_max)
      .field("obstacle_spawn_clearance", c.obstacle_spawn_clearance)
      .field("obstacle_max_draws", c.obstacle_max_draws)
      .field("obstacle_max_restarts", c.obstacle_max_restarts)
      .field("spawn_max_draws", c.spawn_max_draws)
      .enum_field("spawn", c.spawn, kSpawnNames)
      .field("max_accel", c.max_accel)
      .field("max_speed", c.max_speed)
      .field("dt", c.dt)
      .enum_field("action_mode", c.action_mode, kActionModeNames)
      .field("num_rays", c.num_rays)
      .field("ray_spacing_deg", c.ray_spacing_deg)
      .field("detect_range", c.detect_range)
      .field("heading_min_speed_px", c.heading_min_speed_px)
      .enum_field("flock_centre", c.flock_centre, kFlockCentreNames)
      .enum_field("pair_search", c.pair_search, kPairSearchNames)
      .auto_field("arrival_distance", c.arrival_distance)
      .field("episode_steps", c.episode_steps)
      .field("rho_trans", c.rho_trans)
      .field("rho_flock", c.rho_flock)
      .field("rho_col", c.rho_col)
      .field("rho_cross", c.rho_cross)
      .field("rho_step", c.rho_step)
      .field("rho_stab", c.rho_stab)
      .auto_field("flock_threshold", c.flock_threshold)
      .field("collision_threshold", c.collision_threshold)
      .field("crossing_threshold", c.crossing_threshold)
      .enum_field("proximity_unit", c.proximity_unit, kProximityUnitNames)
      .enum_field("proximity_penalty", c.proximity_penalty, kProximityPenaltyNames);
  r.finish();
}

}  // namespace spa
