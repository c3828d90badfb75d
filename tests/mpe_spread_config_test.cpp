// MpeSpreadConfig: MPE2's defaults, the JSON round trip, unknown keys, every validate() error path.
#include <catch2/catch.hpp>

#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "spa/mpe_spread/mpe_spread_config.hpp"
#include "mpe_spread_test_support.hpp"

using spa::Json;
using spa::MpeSpreadConfig;
using spa::test::message_of;

TEST_CASE("the defaults are MPE2's simple_spread_v3 numbers and validate", "[mpe_spread][config]") {
  const MpeSpreadConfig c;
  CHECK_NOTHROW(c.validate());
  CHECK(c.num_agents == 3);
  CHECK(!c.num_landmarks.has_value());
  CHECK(c.resolved_num_landmarks() == 3);
  CHECK(c.local_ratio == 0.5);
  CHECK(c.max_cycles == 25);
  CHECK(!c.terminate_on_success);
  CHECK(c.collision_penalty);
  CHECK(c.num_agent_neighbors == 0);
  CHECK(c.num_landmark_neighbors == 0);
  CHECK(!c.others_as_set);
  // core.py's World, Entity and Agent, simple_env.py's sensitivity, the scenario's size
  CHECK(c.dt == 0.1);
  CHECK(c.damping == 0.25);
  CHECK(c.agent_mass == 1.0);
  CHECK(c.sensitivity == 5.0);
  CHECK(c.agent_size == 0.15);
  CHECK(c.contact_force == 100.0);
  CHECK(c.contact_margin == 1e-3);
  CHECK(c.max_speed == 0.0);
  CHECK(c.spawn_half_size == 1.0);
  CHECK(c.coverage_threshold == 0.1);
  // MPE2's documented observation shape for N = 3: 2 + 2 + 2*3 + 2*2 + 2*2
  CHECK(c.observation_dim() == 18);
}

TEST_CASE("the observation size follows N, the landmarks and partial observability", "[mpe_spread][config]") {
  MpeSpreadConfig c;
  c.num_agents = 5;
  CHECK(c.observation_dim() == 4 + 10 + 8 + 8);
  c.num_landmarks = 2;
  CHECK(c.observation_dim() == 4 + 4 + 8 + 8);
  c.num_agent_neighbors = 2;
  c.num_landmark_neighbors = 4;  // more than there are: zero-padded to 4 records
  CHECK(c.observed_agents() == 2);
  CHECK(c.observed_landmarks() == 4);
  CHECK(c.observation_dim() == 4 + 8 + 4 + 4);
  c.others_as_set = true;  // a presence flag per other-agent record
  CHECK(c.observation_dim() == 4 + 8 + 6 + 4);
  c = MpeSpreadConfig{};
  c.num_agents = 1;  // a lone agent: no others, no communication
  CHECK(c.observation_dim() == 4 + 2);
}

TEST_CASE("to_json writes every field and from_json reads it back", "[mpe_spread][config]") {
  MpeSpreadConfig c;
  c.num_agents = 4;
  c.num_landmarks = 6;
  c.local_ratio = 0.25;
  c.max_cycles = 40;
  c.terminate_on_success = true;
  c.collision_penalty = false;
  c.num_agent_neighbors = 2;
  c.num_landmark_neighbors = 3;
  c.others_as_set = true;
  c.damping = 0.5;
  c.max_speed = 1.5;
  const Json j = c;
  CHECK(j.size() == 19);
  CHECK(j.at("num_landmarks") == 6);
  CHECK(j.at("others_as_set") == true);
  const MpeSpreadConfig back = j.get<MpeSpreadConfig>();
  CHECK(Json(back) == j);
  CHECK(back.num_landmarks == 6);
  CHECK(back.local_ratio == 0.25);
  CHECK(back.terminate_on_success);
  CHECK(!back.collision_penalty);
  CHECK(back.max_speed == 1.5);

  // the defaults round-trip too, num_landmarks as "auto"
  CHECK(Json(MpeSpreadConfig{}).at("num_landmarks") == "auto");
  CHECK(Json(Json(MpeSpreadConfig{}).get<MpeSpreadConfig>()) == Json(MpeSpreadConfig{}));
  CHECK(Json(MpeSpreadConfig{}.resolved()).at("num_landmarks") == 3);
}

TEST_CASE("a JSON document only overrides the keys it names", "[mpe_spread][config]") {
  const auto c = Json{{"num_agents", 5}, {"contact_margin", 0.01}}.get<MpeSpreadConfig>();
  CHECK(c.num_agents == 5);
  CHECK(c.contact_margin == 0.01);
  CHECK(c.local_ratio == 0.5);
  CHECK(c.resolved_num_landmarks() == 5);  // auto follows num_agents
}

TEST_CASE("from_json rejects unknown keys and wrong types, naming them", "[mpe_spread][config]") {
  MpeSpreadConfig c;
  CHECK_THAT(message_of([&] { from_json(Json{{"N", 3}}, c); }), Catch::Contains("env.N"));
  CHECK_THAT(message_of([&] { from_json(Json{{"num_agents", 2.5}}, c); }),
             Catch::StartsWith("invalid env.num_agents = 2.5"));
  CHECK_THAT(message_of([&] { from_json(Json{{"num_landmarks", "many"}}, c); }),
             Catch::StartsWith("invalid env.num_landmarks = \"many\": expected an integer or \"auto\""));
  CHECK_THAT(message_of([&] { from_json(Json{{"others_as_set", 1}}, c); }),
             Catch::StartsWith("invalid env.others_as_set = 1: expected a boolean"));
}

TEST_CASE("every validate() error names its field, value and what is allowed", "[mpe_spread][config]") {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<std::function<void(MpeSpreadConfig&)>, std::string>> cases = {
      {[](MpeSpreadConfig& c) { c.num_agents = 0; }, "invalid env.num_agents = 0: expected an integer in [1, 1024]"},
      {[](MpeSpreadConfig& c) { c.num_agents = 1025; }, "invalid env.num_agents = 1025: expected an integer in [1, 1024]"},
      {[](MpeSpreadConfig& c) { c.num_landmarks = 0; }, "invalid env.num_landmarks = 0: expected an integer in [1, 1024]"},
      {[](MpeSpreadConfig& c) { c.num_landmarks = 2000; }, "invalid env.num_landmarks = 2000"},
      {[](MpeSpreadConfig& c) { c.local_ratio = 1.5; },
       "invalid env.local_ratio = 1.5: expected a number in [0, 1]"},
      {[](MpeSpreadConfig& c) { c.local_ratio = -0.1; }, "invalid env.local_ratio = -0.1"},
      {[](MpeSpreadConfig& c) { c.max_cycles = 0; }, "invalid env.max_cycles = 0: expected >= 1"},
      {[](MpeSpreadConfig& c) { c.num_agent_neighbors = -1; }, "invalid env.num_agent_neighbors = -1"},
      {[](MpeSpreadConfig& c) { c.num_agent_neighbors = 1025; }, "invalid env.num_agent_neighbors = 1025"},
      {[](MpeSpreadConfig& c) { c.num_landmark_neighbors = -2; }, "invalid env.num_landmark_neighbors = -2"},
      {[](MpeSpreadConfig& c) { c.others_as_set = true; },
       "invalid env.others_as_set = true: expected false unless env.num_agent_neighbors > 0"},
      {[](MpeSpreadConfig& c) { c.dt = 0.0; }, "invalid env.dt = 0: expected a finite number > 0"},
      {[](MpeSpreadConfig& c) { c.damping = 1.25; },
       "invalid env.damping = 1.25: expected a number in [0, 1]"},
      {[inf](MpeSpreadConfig& c) { c.agent_mass = inf; }, "invalid env.agent_mass = inf"},
      {[](MpeSpreadConfig& c) { c.sensitivity = -5.0; },
       "invalid env.sensitivity = -5: expected a finite number >= 0"},
      {[](MpeSpreadConfig& c) { c.agent_size = 0.0; }, "invalid env.agent_size = 0"},
      {[](MpeSpreadConfig& c) { c.contact_force = -1.0; }, "invalid env.contact_force = -1"},
      {[](MpeSpreadConfig& c) { c.contact_margin = 0.0; }, "invalid env.contact_margin = 0"},
      {[](MpeSpreadConfig& c) { c.max_speed = -1.0; },
       "invalid env.max_speed = -1: expected a finite number >= 0"},
      {[](MpeSpreadConfig& c) { c.spawn_half_size = -1.0; }, "invalid env.spawn_half_size = -1"},
      {[](MpeSpreadConfig& c) { c.coverage_threshold = -0.1; }, "invalid env.coverage_threshold = -0.1"},
  };
  for (const auto& [change, expected] : cases) {
    MpeSpreadConfig c;
    change(c);
    INFO(expected);
    CHECK_THAT(message_of([&] { c.validate(); }), Catch::StartsWith(expected));
  }
}

TEST_CASE("validate() accepts the edges of the valid ranges", "[mpe_spread][config]") {
  MpeSpreadConfig c;
  c.num_agents = 1;
  c.local_ratio = 0.0;
  c.damping = 1.0;
  c.sensitivity = 0.0;
  c.contact_force = 0.0;
  c.coverage_threshold = 0.0;
  c.max_cycles = 1;
  CHECK_NOTHROW(c.validate());
  c.local_ratio = 1.0;
  c.damping = 0.0;
  c.num_agent_neighbors = MpeSpreadConfig::kMaxNeighbors;
  c.num_landmark_neighbors = 1;
  c.others_as_set = true;
  CHECK_NOTHROW(c.validate());
}
