// FlockingConfig: defaults validate, JSON round trip, unknown keys, every validate() error path.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "spa/flocking/flocking_config.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "test_files.hpp"

using spa::test::message_of;

using spa::FlockingConfig;
using spa::Json;

namespace {

// the message of the std::invalid_argument that `f` throws, or "" when it does not throw
}  // namespace

TEST_CASE("the defaults are the SPEC's numbers and validate", "[config]") {
  const FlockingConfig c;
  CHECK_NOTHROW(c.validate());
  CHECK(c.num_agents == 3);
  CHECK(c.num_obstacles == 10);
  CHECK(c.observation_dim() == 15);
  CHECK(c.flock_centre == spa::FlockCentre::kOthers);
  // the one deviation from SPEC 5's literal reading (docs/spec-choices.md)
  CHECK(c.proximity_unit == spa::ProximityUnit::kUnits);
  CHECK(c.proximity_penalty == spa::ProximityPenalty::kEveryStep);
}

TEST_CASE("to_json writes enums as strings and from_json reads them back", "[config]") {
  FlockingConfig c;
  c.num_agents = 4;
  c.detect_range = 3.5;
  c.flock_centre = spa::FlockCentre::kAll;
  c.proximity_unit = spa::ProximityUnit::kUnits;
  c.proximity_penalty = spa::ProximityPenalty::kTerminalOnly;
  c.obstacle_max_restarts = 7;
  c.action_mode = spa::ActionMode::kCartesian;
  Json j = c;
  CHECK(j.at("flock_centre") == "all");
  CHECK(j.at("action_mode") == "cartesian");
  CHECK(j.at("proximity_unit") == "units");
  CHECK(j.at("proximity_penalty") == "terminal_only");
  CHECK(j.at("num_agents") == 4);

  const FlockingConfig back = j.get<FlockingConfig>();
  CHECK(Json(back) == j);
  CHECK(back.num_agents == 4);
  CHECK(back.detect_range == 3.5);
  CHECK(back.flock_centre == spa::FlockCentre::kAll);
  CHECK(back.proximity_unit == spa::ProximityUnit::kUnits);
  CHECK(back.proximity_penalty == spa::ProximityPenalty::kTerminalOnly);
  CHECK(back.obstacle_max_restarts == 7);
  CHECK(back.action_mode == spa::ActionMode::kCartesian);
  CHECK(FlockingConfig{}.action_mode == spa::ActionMode::kPolarVector);  // the default (spec-choices.md)

  // the defaults round-trip too, and every key of the struct is written
  CHECK(Json(Json(FlockingConfig{}).get<FlockingConfig>()) == Json(FlockingConfig{}));
  CHECK(Json(FlockingConfig{}).size() == 42);
  CHECK(Json(FlockingConfig{}).at("pair_search") == "auto");
  CHECK(Json(FlockingConfig{}).at("map_size") == "auto");
  CHECK(Json{{"pair_search", "cell_grid"}}.get<FlockingConfig>().pair_search == spa::PairSearch::kCellGrid);
  FlockingConfig bad;
  CHECK_THAT(message_of([&] { from_json(Json{{"pair_search", "kd_tree"}}, bad); }),
             Catch::StartsWith("invalid env.pair_search = \"kd_tree\""));
}

TEST_CASE("a JSON file only overrides the keys it names", "[config]") {
  const FlockingConfig c = Json{{"num_obstacles", 4}}.get<FlockingConfig>();
  CHECK(c.num_obstacles == 4);
  CHECK(c.num_agents == 3);
  CHECK(!c.map_size);
  CHECK(c.resolved_map_size() == 36.0);
}

TEST_CASE("from_json rejects unknown keys, wrong types and unknown enum names", "[config]") {
  const std::string unknown = message_of([] { Json{{"num_agent", 3}}.get<FlockingConfig>(); });
  CHECK_THAT(unknown, Catch::Contains("env.num_agent"));
  const std::string type = message_of([] { Json{{"num_agents", "three"}}.get<FlockingConfig>(); });
  CHECK_THAT(type, Catch::Contains("env.num_agents"));
  CHECK_THAT(type, Catch::Contains("integer"));
  const std::string name = message_of([] { Json{{"flock_centre", "mine"}}.get<FlockingConfig>(); });
  CHECK_THAT(name, Catch::Contains("env.flock_centre"));
  CHECK_THAT(name, Catch::Contains("others | all"));
  const std::string penalty =
      message_of([] { Json{{"proximity_penalty", "never"}}.get<FlockingConfig>(); });
  CHECK_THAT(penalty, Catch::Contains("every_step | terminal_only"));
  CHECK_THAT(message_of([] { Json::array().get<FlockingConfig>(); }), Catch::Contains("env"));
}

TEST_CASE("every validate() error names its field", "[config]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  using Edit = std::function<void(FlockingConfig&)>;
  const std::vector<std::pair<std::string, Edit>> cases = {
      {"env.num_agents", [](FlockingConfig& c) { c.num_agents = 0; }},
      {"env.num_obstacles", [](FlockingConfig& c) { c.num_obstacles = -1; }},
      {"env.unit_px", [](FlockingConfig& c) { c.unit_px = 0; }},
      {"env.unit_px", [&](FlockingConfig& c) { c.unit_px = inf; }},
      {"env.map_size", [](FlockingConfig& c) { c.map_size = -36; }},
      {"env.map_size", [&](FlockingConfig& c) { c.map_size = nan; }},
      {"env.agent_radius", [](FlockingConfig& c) { c.agent_radius = 0; }},
      {"env.agent_mass", [](FlockingConfig& c) { c.agent_mass = 0; }},
      {"env.target_size", [](FlockingConfig& c) { c.target_size = 0; }},
      {"env.target_size", [](FlockingConfig& c) { c.target_size = 40; }},
      {"env.target_inset", [](FlockingConfig& c) { c.target_inset = 0.05; }},  // < size / 2
      {"env.target_inset", [](FlockingConfig& c) { c.target_inset = 19; }},    // > G / 2
      {"env.spawn_radius", [](FlockingConfig& c) { c.spawn_radius = -1; }},
      {"env.spawn_radius", [](FlockingConfig& c) { c.spawn_radius = 18; }},  // disc > map
      {"env.min_agent_spacing", [](FlockingConfig& c) { c.min_agent_spacing = -1; }},
      {"env.min_agent_spacing", [](FlockingConfig& c) { c.min_agent_spacing = 3.5; }},  // > 2R
      {"env.min_agent_spacing",
       [](FlockingConfig& c) {  // 2 R allows two agents, not 100 of them
         c.num_agents = 100;
         c.spawn_radius = 1.5;
         c.min_agent_spacing = 2.9;
       }},
      {"env.obstacle_size_min", [](FlockingConfig& c) { c.obstacle_size_min = 0; }},
      {"env.obstacle_size_max", [](FlockingConfig& c) { c.obstacle_size_max = 2; }},  // < min
      {"env.obstacle_size_max",
       [](FlockingConfig& c) {
         c.obstacle_size_min = 30;
         c.obstacle_size_max = 40;
       }},  // > map
      {"env.obstacle_spawn_clearance", [](FlockingConfig& c) { c.obstacle_spawn_clearance = -1; }},
      {"env.obstacle_max_draws", [](FlockingConfig& c) { c.obstacle_max_draws = 0; }},
      {"env.obstacle_max_restarts", [](FlockingConfig& c) { c.obstacle_max_restarts = 0; }},
      {"env.spawn_max_draws", [](FlockingConfig& c) { c.spawn_max_draws = 0; }},
      {"env.num_agents",
       [](FlockingConfig& c) {  // passes the area bound, but random sets are never spaced
         c.num_agents = 12;
         c.spawn_radius = 1.5;
       }},
      {"env.spawn_radius", [](FlockingConfig& c) {  // auto under linear rules: 18 > the map
         c.num_agents = 36;
         c.area_scaling_from = 36;
       }},
      {"env.area_scaling_from", [](FlockingConfig& c) { c.area_scaling_from = -1; }},
      {"env.max_accel", [](FlockingConfig& c) { c.max_accel = 0; }},
      {"env.max_speed", [](FlockingConfig& c) { c.max_speed = -0.5; }},
      {"env.dt", [](FlockingConfig& c) { c.dt = 0; }},
      {"env.num_rays", [](FlockingConfig& c) { c.num_rays = 0; }},
      {"env.ray_spacing_deg", [](FlockingConfig& c) { c.ray_spacing_deg = -30; }},
      {"env.ray_spacing_deg", [](FlockingConfig& c) { c.ray_spacing_deg = 61; }},  // 6 * 61 > 360
      {"env.detect_range", [](FlockingConfig& c) { c.detect_range = 0; }},
      {"env.heading_min_speed_px", [](FlockingConfig& c) { c.heading_min_speed_px = -1; }},
      {"env.flock_centre",
       [](FlockingConfig& c) { c.flock_centre = static_cast<spa::FlockCentre>(9); }},
      {"env.arrival_distance", [](FlockingConfig& c) { c.arrival_distance = 0; }},
      {"env.episode_steps", [](FlockingConfig& c) { c.episode_steps = 0; }},
      {"env.rho_trans", [](FlockingConfig& c) { c.rho_trans = -1; }},
      {"env.rho_flock", [&](FlockingConfig& c) { c.rho_flock = nan; }},
      {"env.rho_col", [](FlockingConfig& c) { c.rho_col = -40; }},
      {"env.rho_cross", [](FlockingConfig& c) { c.rho_cross = -20; }},
      {"env.rho_step", [&](FlockingConfig& c) { c.rho_step = inf; }},
      {"env.rho_stab", [](FlockingConfig& c) { c.rho_stab = -1; }},
      {"env.flock_threshold", [](FlockingConfig& c) { c.flock_threshold = -1; }},
      {"env.collision_threshold", [](FlockingConfig& c) { c.collision_threshold = -0.5; }},
      {"env.collision_threshold", [](FlockingConfig& c) { c.collision_threshold = 5; }},  // > d_detect
      {"env.crossing_threshold", [](FlockingConfig& c) { c.crossing_threshold = -1; }},
      {"env.proximity_unit",
       [](FlockingConfig& c) { c.proximity_unit = static_cast<spa::ProximityUnit>(9); }},
      {"env.proximity_penalty",
       [](FlockingConfig& c) { c.proximity_penalty = static_cast<spa::ProximityPenalty>(9); }},
  };
  for (const auto& [field, edit] : cases) {
    FlockingConfig c;
    edit(c);
    const std::string msg = message_of([&] { c.validate(); });
    INFO("field " << field << ", message '" << msg << "'");
    CHECK_THAT(msg, Catch::StartsWith("invalid " + field + " = "));
    CHECK_THAT(msg, Catch::Contains("expected"));
  }
}

TEST_CASE("validate() accepts the edges of the valid ranges", "[config]") {
  FlockingConfig c;
  c.num_agents = 1;
  c.num_obstacles = 0;
  c.obstacle_size_min = c.obstacle_size_max = 4;
  c.spawn_radius = 0.5 * c.resolved_map_size() - c.agent_radius;  // the spawn disc exactly fits
  c.min_agent_spacing = 0;
  c.num_rays = 1;
  c.collision_threshold = c.detect_range;
  CHECK_NOTHROW(c.validate());
}

TEST_CASE("the lengths SPEC ties to n default to auto and follow env.num_agents", "[config]") {
  FlockingConfig c;
  CHECK_FALSE(c.spawn_radius.has_value());
  CHECK_FALSE(c.arrival_distance.has_value());
  CHECK_FALSE(c.flock_threshold.has_value());
  // n = 3: exactly the paper's 1.5, 3 and 1.5 units
  CHECK(c.resolved_spawn_radius() == 1.5);
  CHECK(c.resolved_arrival_distance() == 3.0);
  CHECK(c.resolved_flock_threshold() == 1.5);
  for (const auto& [n, r, d_arr, th_f] : std::vector<std::tuple<int, double, double, double>>{
           {6, 3.0, 6.0, 3.0}, {9, 4.5, 9.0, 4.5}, {12, 6.0, 12.0, 6.0}}) {
    c.num_agents = n;
    const FlockingConfig res = c.resolved();
    CHECK(*res.spawn_radius == r);
    CHECK(*res.arrival_distance == d_arr);
    CHECK(*res.flock_threshold == th_f);
    CHECK_NOTHROW(res.validate());
  }
  // a number wins over the rule
  c.arrival_distance = 2.5;
  CHECK(c.resolved_arrival_distance() == 2.5);
  CHECK(*c.resolved().arrival_distance == 2.5);
}

TEST_CASE("beyond env.area_scaling_from agents the auto arena grows like sqrt(n)", "[config]") {
  FlockingConfig c;
  // n = 24: the paper's linear rules, the 36-unit map
  c.num_agents = 24;
  CHECK(c.area_scale() == 1.0);
  CHECK(c.resolved_map_size() == 36.0);
  CHECK(c.resolved_spawn_radius() == 12.0);
  CHECK(c.resolved_arrival_distance() == 24.0);
  CHECK(c.resolved_flock_threshold() == 12.0);
  // n = 48: the n = 24 arena times sqrt(2) = 1.41421356...; linear rules would give a 24-unit
  // spawn radius that no 36-unit map holds, and d_arr = 48 beyond the map's diagonal
  c.num_agents = 48;
  CHECK(c.resolved_map_size() == Approx(50.91168824543142).epsilon(1e-14));
  CHECK(c.resolved_spawn_radius() == Approx(16.970562748477143).epsilon(1e-14));
  CHECK(c.resolved_arrival_distance() == Approx(33.941125496954285).epsilon(1e-14));
  CHECK(c.resolved_flock_threshold() == Approx(16.970562748477143).epsilon(1e-14));
  CHECK_NOTHROW(c.validate());
  CHECK_NOTHROW(spa::FlockingEnv(c).reset(7));
  // the same 48 agents on the paper's map, as the linear rules had it, are refused by name
  FlockingConfig linear = c;
  linear.area_scaling_from = 48;
  CHECK(linear.resolved_map_size() == 36.0);
  CHECK(linear.resolved_spawn_radius() == 24.0);
  CHECK_THAT(message_of([&] { linear.validate(); }),
             Catch::StartsWith("invalid env.spawn_radius = 24"));
  // a number wins; the threshold itself is checked
  c.map_size = 60.0;
  CHECK(c.resolved_map_size() == 60.0);
  CHECK(*c.resolved().map_size == 60.0);
  c.area_scaling_from = 0;
  CHECK_THAT(message_of([&] { c.validate(); }),
             Catch::StartsWith("invalid env.area_scaling_from = 0"));
}

TEST_CASE("env.spawn: whole_set up to env.area_scaling_from agents, sequential beyond", "[config]") {
  FlockingConfig c;
  c.num_agents = 24;
  CHECK(c.resolved_spawn() == spa::SpawnMethod::kWholeSet);
  CHECK(c.resolved().spawn == spa::SpawnMethod::kWholeSet);
  c.num_agents = 25;
  CHECK(c.resolved_spawn() == spa::SpawnMethod::kSequential);
  c.area_scaling_from = 30;  // the threshold is the arena's
  CHECK(c.resolved_spawn() == spa::SpawnMethod::kWholeSet);
  c.spawn = spa::SpawnMethod::kSequential;  // a choice wins
  CHECK(c.resolved_spawn() == spa::SpawnMethod::kSequential);
  // through JSON by name, "auto" included
  const Json j = c;
  CHECK(j.at("spawn") == "sequential");
  FlockingConfig back;
  from_json(Json{{"spawn", "whole_set"}}, back);
  CHECK(back.spawn == spa::SpawnMethod::kWholeSet);
  from_json(Json{{"spawn", "auto"}}, back);
  CHECK(back.spawn == spa::SpawnMethod::kAuto);
  CHECK_THAT(message_of([&] { from_json(Json{{"spawn", "lattice"}}, back); }),
             Catch::StartsWith("invalid env.spawn = \"lattice\": expected one of auto | whole_set | sequential"));
}

TEST_CASE("192 agents: the whole-set draw is refused naming env.spawn, the sequential one passes", "[config]") {
  FlockingConfig c;
  c.num_agents = 192;
  c.neighbours = 4;
  CHECK_NOTHROW(c.validate());  // auto: sequential
  c.spawn = spa::SpawnMethod::kWholeSet;
  c.spawn_max_draws = 2000;  // enough to show it, cheap to probe
  const std::string msg = message_of([&] { c.validate(); });
  CHECK_THAT(msg, Catch::StartsWith("invalid env.num_agents = 192 with env.spawn_radius = 33.9411"));
  CHECK_THAT(msg, Catch::Contains("found 0; set env.spawn = sequential"));
  // sequential cannot beat packing: 30 agents 1 unit apart would cover 0.83 of the disc grown by
  // half a spacing, past random sequential adsorption's jamming coverage (about 0.55)
  c.spawn = spa::SpawnMethod::kSequential;
  c.num_agents = 30;
  c.spawn_radius = 2.5;
  c.spawn_max_draws = 200;
  const std::string seq = message_of([&] { c.validate(); });
  CHECK_THAT(seq, Catch::StartsWith("invalid env.num_agents = 30 with env.spawn_radius = 2.5"));
  CHECK_THAT(seq, Catch::Contains("env.spawn = sequential to place every agent within env.spawn_max_draws = 200"));
}

TEST_CASE("auto lengths round-trip through JSON as \"auto\"", "[config]") {
  FlockingConfig c;
  c.flock_threshold = 2.0;
  const Json j = c;
  CHECK(j.at("spawn_radius") == "auto");
  CHECK(j.at("arrival_distance") == "auto");
  CHECK(j.at("flock_threshold") == 2.0);
  FlockingConfig back;
  back.spawn_radius = 9.0;  // "auto" in the JSON resets it
  from_json(j, back);
  CHECK_FALSE(back.spawn_radius.has_value());
  CHECK(back.flock_threshold == 2.0);
  FlockingConfig bad;
  const std::string msg = message_of([&] { from_json(Json{{"spawn_radius", "big"}}, bad); });
  CHECK_THAT(msg, Catch::StartsWith("invalid env.spawn_radius = \"big\""));
  CHECK_THAT(msg, Catch::Contains("a number or \"auto\""));
}

TEST_CASE("an agent set the spawn cannot draw is refused, naming the fields", "[config]") {
  FlockingConfig c;
  c.num_agents = 12;
  c.spawn_radius = 1.5;  // 12 agents 1 unit apart barely pack into a disc of radius 2
  const std::string msg = message_of([&] { c.validate(); });
  CHECK_THAT(msg, Catch::StartsWith("invalid env.num_agents = 12 with env.spawn_radius = 1.5"));
  CHECK_THAT(msg, Catch::Contains("env.min_agent_spacing = 1"));
  CHECK_THAT(msg, Catch::Contains("env.spawn_max_draws"));
  // the same agents in the auto disc (radius 6) are fine, and so are fewer in the small one
  c.spawn_radius.reset();
  CHECK_NOTHROW(c.validate());
  c.num_agents = 4;
  c.spawn_radius = 1.5;
  CHECK_NOTHROW(c.validate());
}

TEST_CASE("an obstacle set that cannot be placed is refused up front, naming the fields", "[config]") {
  FlockingConfig c;
  c.num_obstacles = 1000;
  // 500 discs of diameter 3 cover 500 pi 1.5^2 = 3534.29 units^2 and 500 squares of side 3 cover
  // 4500: 8034.29 against the 36^2 - pi (1.5 + 0.2)^2 = 1286.92 of the map beside the spawn disc
  std::string msg = message_of([&] { c.validate(); });
  CHECK_THAT(msg, Catch::StartsWith("invalid env.num_obstacles = 1000 with env.obstacle_size_min = 3 units"));
  CHECK_THAT(msg, Catch::Contains("500 discs and 500 squares cover at least 8034.29 units^2"));
  CHECK_THAT(msg, Catch::Contains("at most the 1286.92 units^2"));
  // past the area bound, the probe resets: 60 obstacles fit by area (482 units^2 at their
  // smallest) but not in 3 restarts of random placement
  c.num_obstacles = 60;
  c.obstacle_max_restarts = 3;
  msg = message_of([&] { c.validate(); });
  CHECK_THAT(msg, Catch::StartsWith("invalid env.num_obstacles = 60 (obstacle sizes 3 to 5 units"));
  CHECK_THAT(msg, Catch::Contains("a probe reset could not place them"));
  CHECK_THAT(msg, Catch::Contains("env.obstacle_max_restarts"));
  // the paper's 10, and a crowded 30, are placed
  c.obstacle_max_restarts = FlockingConfig{}.obstacle_max_restarts;
  c.num_obstacles = 30;
  CHECK_NOTHROW(c.validate());
  c.num_obstacles = 10;
  CHECK_NOTHROW(c.validate());
}

TEST_CASE("env.neighbours: 0 keeps SPEC 3's observation, k sizes it by k alone", "[config]") {
  FlockingConfig c;
  CHECK(c.neighbours == 0);
  CHECK(c.observation_dim() == 15);
  c.neighbours = 6;
  CHECK(c.observation_dim() == 2 + 30 + 7 + 2);
  c.num_agents = 12;
  CHECK(c.observation_dim() == 2 + 30 + 7 + 2);
  c.neighbours = -1;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("env.neighbours") && Catch::Contains("-1"));
  c.neighbours = 1025;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("env.neighbours"));
  spa::Json j;
  c.neighbours = 4;
  spa::to_json(j, c);
  CHECK(j.at("neighbours") == 4);
}
