// Reynolds' boids on hand-built observations (default env: n = 3, G = 36 units, v_max = 0.5
// units/step, F_max = 0.5, 7 rays over d_detect = 4 units; default boids weights).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "spa/boids/boids_policy.hpp"

using spa::ApfConfig;
using spa::BoidsConfig;
using spa::BoidsPolicy;
using spa::FlockingConfig;

namespace {

// target at (10, 0), others at (0.5, 0) and (0, 3) units, nothing seen, velocity (0.25, 0)
std::vector<double> observation() {
  std::vector<double> o(15, 1.0);
  o[0] = 10.0 / 36;
  o[1] = 0.0;
  o[2] = 0.5 / 36;
  o[3] = 0.0;
  o[4] = 0.0;
  o[5] = 3.0 / 36;
  o[13] = 0.25 / 0.5;
  o[14] = 0.0;
  return o;
}

}  // namespace

TEST_CASE("boids: each term and the action by hand", "[boids]") {
  FlockingConfig cartesian;
  cartesian.action_mode = spa::ActionMode::kCartesian;
  const BoidsPolicy policy(BoidsConfig{}, ApfConfig{}, cartesian);
  const auto obs = observation();
  const spa::BoidsForces f = policy.forces(obs.data());
  // the neighbour at 0.5 units, inside d_sep = 1: -2 (1 - 0.5) / 1 along +x
  CHECK(f.separation.x() == Approx(-1.0));
  CHECK(f.separation.y() == Approx(0.0).margin(1e-15));
  // 0.1 times the mean offset ((0.5 + 0) / 2, (0 + 3) / 2)
  CHECK(f.cohesion.x() == Approx(0.025));
  CHECK(f.cohesion.y() == Approx(0.15));
  // v* = 0.5 * min(1, 10 / 3) towards the target; 1.0 * (v* - v) = (0.25, 0)
  CHECK(f.alignment.x() == Approx(0.25));
  CHECK(f.seek.x() == Approx(0.5));
  CHECK(f.avoidance.norm() == 0.0);
  // total (-0.225, 0.15), |F| = 0.270 < F_max: the Cartesian action is F / F_max
  double action[2];
  policy.act_one(obs.data(), action);
  CHECK(action[0] == Approx(-0.45));
  CHECK(action[1] == Approx(0.3));
  // the same force as the default polar_vector action: |F| / F_max = 0.5408, then F / |F|
  const BoidsPolicy polar_vector(BoidsConfig{}, ApfConfig{}, FlockingConfig{});
  double pv[3];
  polar_vector.act_one(obs.data(), pv);
  CHECK(pv[0] == Approx(std::hypot(0.225, 0.15) / 0.5));
  CHECK(pv[1] == Approx(-0.225 / std::hypot(0.225, 0.15)));
  CHECK(pv[2] == Approx(0.15 / std::hypot(0.225, 0.15)));
}

TEST_CASE("boids: avoidance is the APF collision term, weighted", "[boids]") {
  BoidsConfig c;
  c.w_avoidance = 2.0;
  const ApfConfig apf;
  const FlockingConfig env;
  const BoidsPolicy policy(c, apf, env);
  auto obs = observation();
  obs[9] = 0.1;  // the centre ray (along the heading, +x) reads 0.4 units < d_col = 1
  const spa::ApfPolicy reference(apf, env);
  const Eigen::Vector2d col = reference.apf_forces(obs.data()).col;
  REQUIRE(col.x() < 0.0);  // pushed back against the ray
  const spa::BoidsForces f = policy.forces(obs.data());
  CHECK(f.avoidance.x() == Approx(2.0 * col.x()));
  CHECK(f.avoidance.y() == Approx(2.0 * col.y()).margin(1e-12));
}

TEST_CASE("boids: config validation and JSON round trip", "[boids]") {
  BoidsConfig c;
  c.separation_distance = 0.0;
  REQUIRE_THROWS_WITH(c.validate(), Catch::Contains("boids.separation_distance = 0"));
  c = BoidsConfig{};
  c.w_cohesion = -1.0;
  REQUIRE_THROWS_WITH(c.validate(), Catch::Contains("boids.w_cohesion"));
  c = BoidsConfig{};
  c.w_seek = 0.75;
  spa::Json j;
  to_json(j, c);
  BoidsConfig back;
  from_json(j, back);
  CHECK(back.w_seek == 0.75);
  j["w_sek"] = 1.0;
  REQUIRE_THROWS_WITH(from_json(j, back), Catch::Contains("w_sek"));
  BoidsPolicy policy(c, ApfConfig{}, FlockingConfig{});
  spa::AgentArray actions;
  REQUIRE_THROWS_AS(policy.act(spa::AgentArray::Zero(3, 14), actions), std::invalid_argument);
}
