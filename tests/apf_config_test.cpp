// ApfConfig: defaults, validation messages that name the field, the JSON round trip.

#include <catch2/catch.hpp>

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "spa/apf/apf_config.hpp"

using spa::ApfConfig;
using spa::Json;

namespace {

// the message of the std::invalid_argument that validate() throws, or "" if it does not
std::string validation_error(const ApfConfig& c) {
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("apf config: defaults are SPEC 6 and valid", "[apf][config]") {
  const ApfConfig c;
  CHECK_FALSE(c.arrival_distance.has_value());      // auto: the env's d_arr = n
  CHECK_FALSE(c.beta_nav.has_value());              // auto: 1 / d_arr
  const ApfConfig r = c.resolved(3.0);              // the paper's n = 3
  CHECK(*r.arrival_distance == 3.0);
  CHECK(*r.beta_nav == 1.0 / 3.0);
  CHECK(c.flock_safe_distance == 1.0);              // d_fs
  CHECK(c.beta_flock == Approx(0.1));               // 0.1 / d_fs
  CHECK(c.collision_safe_distance == 1.0);          // d_col
  CHECK(c.beta_col == 5.0);
  CHECK(c.collision_delta_per_30deg == Approx(0.2));
  CHECK(c.crossing_safe_distance == 1.0);           // d_cross
  CHECK(c.beta_cross == 5.0);
  CHECK(c.force_scale == 1.0);
  CHECK_NOTHROW(c.validate());
}

TEST_CASE("apf config: every bad field is named in the error", "[apf][config]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  // (field, a bad value's setter); each case starts from the defaults
  const std::vector<std::pair<std::string, std::function<void(ApfConfig&)>>> cases = {
      {"apf.arrival_distance", [](ApfConfig& c) { c.arrival_distance = 0.0; }},
      {"apf.arrival_distance", [&](ApfConfig& c) { c.arrival_distance = inf; }},
      {"apf.beta_nav", [](ApfConfig& c) { c.beta_nav = -0.1; }},
      {"apf.beta_nav", [&](ApfConfig& c) { c.beta_nav = nan; }},
      {"apf.flock_safe_distance", [](ApfConfig& c) { c.flock_safe_distance = -1.0; }},
      {"apf.beta_flock", [](ApfConfig& c) { c.beta_flock = -1.0; }},
      {"apf.collision_safe_distance", [](ApfConfig& c) { c.collision_safe_distance = 0.0; }},
      {"apf.beta_col", [&](ApfConfig& c) { c.beta_col = inf; }},
      {"apf.collision_delta_per_30deg", [](ApfConfig& c) { c.collision_delta_per_30deg = -0.2; }},
      {"apf.crossing_safe_distance", [&](ApfConfig& c) { c.crossing_safe_distance = nan; }},
      {"apf.beta_cross", [](ApfConfig& c) { c.beta_cross = -5.0; }},
      {"apf.force_scale", [](ApfConfig& c) { c.force_scale = 0.0; }},
      {"apf.repulsion_min_distance", [](ApfConfig& c) { c.repulsion_min_distance = 0.0; }},
      {"apf.repulsion_min_distance", [](ApfConfig& c) { c.repulsion_min_distance = 1e-9; }},
      // at d_col the capped repulsion (1/d - 1/d_col) would be 0 and then attractive
      {"apf.repulsion_min_distance", [](ApfConfig& c) { c.repulsion_min_distance = 1.0; }},
      {"apf.repulsion_min_distance",
       [](ApfConfig& c) {
         c.crossing_safe_distance = 0.5;
         c.repulsion_min_distance = 0.6;
       }},
  };
  for (const auto& [field, set_bad] : cases) {
    ApfConfig c;
    set_bad(c);
    const std::string message = validation_error(c);
    INFO("field " << field << ", message '" << message << "'");
    CHECK(message.rfind("invalid " + field + " = ", 0) == 0);
    CHECK(message.find(": expected ") != std::string::npos);
  }
}

TEST_CASE("apf config: zero gains are valid (they switch a force off)", "[apf][config]") {
  ApfConfig c;
  c.beta_nav = c.beta_flock = c.beta_col = c.beta_cross = c.collision_delta_per_30deg = 0.0;
  CHECK_NOTHROW(c.validate());
}

TEST_CASE("apf config: JSON round trip keeps every field", "[apf][config]") {
  ApfConfig c;
  c.arrival_distance = 4.0;
  c.beta_nav = 0.25;
  c.flock_safe_distance = 1.5;
  c.beta_flock = 0.2;
  c.collision_safe_distance = 1.25;
  c.beta_col = 6.0;
  c.collision_delta_per_30deg = 0.1;
  c.crossing_safe_distance = 0.75;
  c.beta_cross = 7.0;
  c.force_scale = 0.5;
  c.repulsion_min_distance = 0.01;

  const Json j = c;
  CHECK(j.size() == 11);
  const ApfConfig back = j.get<ApfConfig>();
  CHECK(back.arrival_distance == c.arrival_distance);
  CHECK(back.beta_nav == c.beta_nav);
  CHECK(back.flock_safe_distance == c.flock_safe_distance);
  CHECK(back.beta_flock == c.beta_flock);
  CHECK(back.collision_safe_distance == c.collision_safe_distance);
  CHECK(back.beta_col == c.beta_col);
  CHECK(back.collision_delta_per_30deg == c.collision_delta_per_30deg);
  CHECK(back.crossing_safe_distance == c.crossing_safe_distance);
  CHECK(back.beta_cross == c.beta_cross);
  CHECK(back.force_scale == c.force_scale);
  CHECK(back.repulsion_min_distance == c.repulsion_min_distance);
  CHECK(Json(back) == j);
}

TEST_CASE("apf config: JSON only overrides the keys it names", "[apf][config]") {
  const ApfConfig c = Json{{"beta_col", 2.5}}.get<ApfConfig>();
  CHECK(c.beta_col == 2.5);
  CHECK(c.beta_cross == 5.0);
  CHECK_FALSE(c.arrival_distance.has_value());
}

TEST_CASE("apf config: auto d_arr and beta_nav follow the env's d_arr", "[apf][config]") {
  ApfConfig c;
  const ApfConfig twelve = c.resolved(12.0);  // n = 12
  CHECK(*twelve.arrival_distance == 12.0);
  CHECK(*twelve.beta_nav == 1.0 / 12.0);
  c.arrival_distance = 4.0;  // beta_nav follows the APF's own d_arr
  CHECK(*c.resolved(12.0).beta_nav == 0.25);
  c.beta_nav = 0.5;  // numbers win
  CHECK(*c.resolved(12.0).beta_nav == 0.5);
  CHECK(Json(ApfConfig{}).at("beta_nav") == "auto");
}

TEST_CASE("apf config: unknown keys and wrong types are rejected", "[apf][config]") {
  ApfConfig c;
  try {
    from_json(Json{{"beta_nav", 0.5}, {"betanav", 1.0}}, c);
    FAIL("unknown key accepted");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("apf.betanav"));
  }
  try {
    from_json(Json{{"beta_nav", "fast"}}, c);
    FAIL("string accepted for a number");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("apf.beta_nav") && Catch::Contains("a number"));
  }
  CHECK_THROWS_AS(from_json(Json::array({1, 2}), c), std::invalid_argument);
}
