#include <catch2/catch.hpp>

#include <cmath>

#include "spa/baselines/baseline_policies.hpp"
#include "spa/core/evaluator.hpp"
#include "spa/flocking/flocking_env.hpp"

using spa::AgentArray;
using spa::FlockingConfig;

TEST_CASE("baselines: standing still is zero force in either action mode", "[baselines]") {
  FlockingConfig polar;
  polar.action_mode = spa::ActionMode::kPolar;
  spa::StandStillPolicy still(polar);
  AgentArray obs = AgentArray::Random(3, polar.observation_dim()), a;
  still.act(obs, a);
  for (int i = 0; i < 3; ++i) {
    CHECK(a(i, 0) == -1.0);  // u0 = -1: F = 0
    CHECK(a(i, 1) == 0.0);
  }
  FlockingConfig cart;
  cart.action_mode = spa::ActionMode::kCartesian;
  spa::StandStillPolicy still_c(cart);
  still_c.act(obs, a);
  CHECK(a(0, 0) == 0.0);
  CHECK(a(0, 1) == 0.0);
  FlockingConfig vec;
  vec.action_mode = spa::ActionMode::kPolarVector;
  spa::StandStillPolicy still_v(vec);
  still_v.act(AgentArray::Random(3, vec.observation_dim()), a);
  REQUIRE(a.cols() == 3);
  CHECK(a.row(2).isZero());  // |u0| = 0: no force
  CHECK_THROWS_AS(still.act(AgentArray::Zero(3, 4), a), std::invalid_argument);
}

TEST_CASE("baselines: standing still scores the step penalty, 100 x -1/36", "[baselines]") {
  FlockingConfig c;
  spa::FlockingEnv env(c);
  spa::StandStillPolicy still(c);
  spa::EvalConfig ec;
  ec.episodes = 50;
  const auto m = spa::evaluate(env, still, ec).metrics;
  CHECK(m.at("time_steps").mean == 100.0);
  CHECK(m.at("force").mean == 0.0);
  CHECK(m.at("success_rate").mean == 0.0);
  // spawned 1 unit apart and 2 units from every obstacle, and on these 50 seeds more than
  // th_col from the walls: no proximity penalty, no motion (over 2 500 seeds a few spawns near a
  // wall pay r_col: -2.787 under units, -2.985 under px)
  CHECK(m.at("reward").mean == Approx(-100.0 / 36.0));
}

TEST_CASE("baselines: crash steers at full thrust into the nearest obstacle seen", "[baselines]") {
  FlockingConfig c;  // 7 rays, 30 degrees apart, heading first (target 10 units east, at rest)
  c.action_mode = spa::ActionMode::kPolar;
  spa::CrashPolicy crash(c);
  std::vector<double> obs(c.observation_dim(), 0.0);
  obs[0] = 10.0 / c.resolved_map_size();  // target east: the heading at rest
  obs[2] = 0.3;                // the others far away
  obs[5] = -0.3;
  const int rays = 2 + 2 * (c.num_agents - 1);
  for (int k = 0; k < c.num_rays; ++k) obs[rays + k] = 1.0;  // nothing in range
  double a[2];
  crash.act_one(obs.data(), a);
  CHECK(a[0] == Approx(1.0));   // full thrust
  CHECK(a[1] == Approx(-1.0));  // away from the target: west (u1 = +-1)
  // something 1 unit away on the ray at +60 degrees (index 5), something further at -90 (index 0)
  obs[rays + 5] = 0.25;
  obs[rays + 0] = 0.5;
  crash.act_one(obs.data(), a);
  CHECK(a[0] == Approx(1.0));
  CHECK(a[1] == Approx(60.0 / 180.0));
  // in an episode it ends in a collision quickly
  spa::FlockingEnv env(c);
  spa::EvalConfig ec;
  ec.episodes = 50;
  const auto m = spa::evaluate(env, crash, ec).metrics;
  CHECK(m.at("collision_rate").mean + m.at("crossing_rate").mean >= 0.9);
  CHECK(m.at("time_steps").mean < 40.0);
}
