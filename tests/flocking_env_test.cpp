// The flocking env on hand-built states. Default config unless a test says otherwise:
// unit 20 px, map 720 px, agent radius 4 px, F_max 10 px/step^2, v_max 10 px/step,
// d_detect 80 px, th_col 10 px, th_cross 20 px, th_f 30 px, d_arr 60 px, weights rho / 36.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/flocking/cell_grid.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/flocking/geometry.hpp"

using Eigen::Vector2d;
using spa::AgentArray;
using spa::FlockingConfig;
using spa::FlockingEnv;
using spa::FlockingState;
using spa::Outcome;

namespace {

/// The StepResult code of a flocking outcome.
int code(Outcome o) { return static_cast<int>(o); }

// two obstacles (one disc, one square) so that hand-built states stay small
FlockingConfig small_config() {
  FlockingConfig c;
  c.num_obstacles = 2;
  c.action_mode = spa::ActionMode::kPolar;  // SPEC 2's mapping, which these tests check
  return c;
}

// agents at `pos` with velocities `vel`, obstacles parked in the far corner area (more than
// 84 px = d_detect + agent radius from every agent the tests place below x, y < 400)
FlockingState hand_state(const spa::FlockingModel& m, const std::vector<Vector2d>& pos,
                         const std::vector<Vector2d>& vel, const Vector2d& target) {
  FlockingState s;
  const int n = static_cast<int>(pos.size());
  s.positions.resize(n, 2);
  s.velocities.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    s.positions.row(i) << pos[i].x(), pos[i].y();
    s.velocities.row(i) << vel[i].x(), vel[i].y();
  }
  s.target = target;
  s.disc_centres.resize(1, 2);
  s.disc_centres.row(0) << 620, 620;
  s.disc_radii.setConstant(1, 20);
  s.square_centres.resize(1, 2);
  s.square_centres.row(0) << 620, 100;
  s.square_half_sides.setConstant(1, 20);
  spa::update_previous_distances(m, s);
  return s;
}

// u0 = -1 is zero thrust: agents coast on their velocities
AgentArray coast(int n) {
  AgentArray a(n, 2);
  a.col(0).setConstant(-1.0);
  a.col(1).setZero();
  return a;
}

// zero thrust in any action mode, shaped for `env` (the default env's actions have 3 components)
AgentArray zero_thrust(const FlockingEnv& env) {
  AgentArray a = AgentArray::Zero(env.num_agents(), env.action_spec().dim());
  if (env.config().action_mode == spa::ActionMode::kPolar) a.col(0).setConstant(-1.0);
  return a;
}

const Vector2d kZero(0, 0);

}  // namespace

// --- actions and dynamics -------------------------------------------------------------------

TEST_CASE("force mapping F = (u0 + 1)/2 F_max, phi = u1 pi, and the angle wraps", "[env]") {
  FlockingEnv env(small_config());
  const auto& m = env.model();
  REQUIRE(m.max_force == Approx(10.0));  // 1 * 0.5 units/step^2 * 20 px
  REQUIRE(m.max_speed == Approx(10.0));
  const Vector2d target(380, 380);
  env.set_state(hand_state(m, {{100, 100}, {200, 200}, {300, 100}}, {kZero, kZero, kZero}, target));

  AgentArray a(3, 2);
  a << 0.0, 0.5,   // F = 5, phi = pi/2: straight up
      1.0, 1.0,    // F = 10, u1 = 1 wraps to -1: phi = -pi, straight left
      -1.0, 0.3;   // F = 0
  const auto& r = env.step(a);
  const auto& s = env.state();
  CHECK(s.velocities(0, 0) == Approx(0).margin(1e-12));
  CHECK(s.velocities(0, 1) == Approx(5));
  CHECK(s.positions(0, 1) == Approx(105));
  CHECK(s.velocities(1, 0) == Approx(-10));
  CHECK(s.velocities(1, 1) == Approx(0).margin(1e-12));
  CHECK(s.positions(1, 0) == Approx(190));
  CHECK(s.velocities(2, 0) == 0.0);
  CHECK(s.positions(2, 0) == 300.0);
  // F in units/step^2 and r_stab = -F / unit
  CHECK(r.info(0, spa::kInfoForce) == Approx(0.25));
  CHECK(r.info(1, spa::kInfoForce) == Approx(0.5));
  CHECK(r.info(2, spa::kInfoForce) == 0.0);
  CHECK(r.reward_terms(0, spa::kStab) == Approx(-0.25));
  CHECK(r.reward_terms(1, spa::kStab) == Approx(-0.5));
  CHECK(r.reward_terms(2, spa::kStab) == 0.0);
}

TEST_CASE("out-of-box actions: u0 is clipped, u1 wraps periodically", "[env]") {
  FlockingEnv clipped(small_config());
  FlockingEnv inside(small_config());
  const auto state = hand_state(clipped.model(), {{100, 100}, {200, 200}, {300, 100}},
                                {kZero, kZero, kZero}, {380, 380});
  clipped.set_state(state);
  inside.set_state(state);
  AgentArray a(3, 2), b(3, 2);
  a << 5.0, 2.5,  -7.0, 0.2,  1.5, -1.5;
  b << 1.0, 0.5,  -1.0, 0.2,  1.0, 0.5;  // 2.5 and -1.5 both wrap to 0.5
  clipped.step(a);
  inside.step(b);
  for (int i = 0; i < 3; ++i) {
    CHECK(clipped.state().velocities(i, 0) == Approx(inside.state().velocities(i, 0)).margin(1e-12));
    CHECK(clipped.state().velocities(i, 1) == Approx(inside.state().velocities(i, 1)).margin(1e-12));
  }
  CHECK(clipped.state().velocities(0, 1) == Approx(10));
  CHECK(clipped.last_result().info(0, spa::kInfoForce) == Approx(0.5));
}

TEST_CASE("polar_abs and polar_vector actions: F = |u0| F_max, angle u1 pi or atan2(u2, u1)",
          "[env]") {
  FlockingConfig c = small_config();  // F_max = 0.5 units = 10 px/step^2
  c.action_mode = spa::ActionMode::kPolarAbs;
  FlockingEnv env(c);
  CHECK(env.action_spec().dim() == 2);
  CHECK(env.action_spec().periodic == std::vector<bool>{false, true});
  const Vector2d target(380, 380);
  const auto state = hand_state(env.model(), {{100, 100}, {200, 200}, {300, 100}},
                                {kZero, kZero, kZero}, target);
  env.set_state(state);
  AgentArray a(3, 2);
  a << -0.5, 0.5,  // |u0| = 0.5: 5 px/step^2 north (phi = pi/2); the sign of u0 does not matter
      0.3, -1.5,   // 3 px/step^2 at -1.5 pi, wrapped to 0.5 pi: north
      0.0, 0.7;    // zero force at the centre of the box, whatever the angle
  env.step(a);
  CHECK(env.state().velocities(0, 0) == Approx(0.0).margin(1e-12));
  CHECK(env.state().velocities(0, 1) == Approx(5));
  CHECK(env.state().velocities(1, 0) == Approx(0.0).margin(1e-12));
  CHECK(env.state().velocities(1, 1) == Approx(3));
  CHECK(env.state().velocities(2, 0) == 0.0);
  CHECK(env.state().velocities(2, 1) == 0.0);
  CHECK(env.last_result().info(0, spa::kInfoForce) == Approx(0.25));

  c.action_mode = spa::ActionMode::kPolarVector;
  FlockingEnv vec(c);
  CHECK(vec.action_spec().dim() == 3);
  CHECK(vec.action_spec().periodic == std::vector<bool>{false, false, false});
  vec.set_state(hand_state(vec.model(), {{100, 100}, {200, 200}, {300, 100}},
                           {kZero, kZero, kZero}, target));
  AgentArray v(3, 3);
  v << 1.0, 0.0, -0.2,  // full thrust south: the direction's length is irrelevant
      -0.6, -0.3, 0.3,  // 6 px/step^2 towards the north-west (atan2(0.3, -0.3) = 3 pi / 4)
      0.5, 0.0, 0.0;    // no direction: phi = 0, east
  vec.step(v);
  CHECK(vec.state().velocities(0, 0) == Approx(0.0).margin(1e-12));
  CHECK(vec.state().velocities(0, 1) == Approx(-10));
  CHECK(vec.state().velocities(1, 0) == Approx(-6 / std::sqrt(2.0)));
  CHECK(vec.state().velocities(1, 1) == Approx(6 / std::sqrt(2.0)));
  CHECK(vec.state().velocities(2, 0) == Approx(5));
  CHECK(vec.state().velocities(2, 1) == 0.0);
  CHECK_THROWS_WITH(vec.step(a), Catch::Contains("expected [3, 3]"));
}

TEST_CASE("cartesian actions: F = (u0, u1) F_max, scaled back onto the disc", "[env]") {
  FlockingConfig c = small_config();
  c.action_mode = spa::ActionMode::kCartesian;
  FlockingEnv env(c);
  CHECK(env.action_spec().periodic == std::vector<bool>{false, false});
  CHECK(FlockingEnv(small_config()).action_spec().periodic == std::vector<bool>{false, true});
  // the default, polar_vector: (|F|, direction vector), no periodic component
  CHECK(FlockingEnv().action_spec().periodic == std::vector<bool>{false, false, false});
  const Vector2d target(380, 380);
  env.set_state(hand_state(env.model(), {{100, 100}, {200, 200}, {300, 100}},
                           {kZero, kZero, kZero}, target));
  AgentArray a(3, 2);
  a << 0.3, -0.4,  // F = (3, -4) px/step^2, |F| = 5
      1.0, 1.0,    // (10, 10) is outside the disc: F = (7.07, 7.07), |F| = 10
      0.0, 0.0;    // zero force, mid-box
  const auto& r = env.step(a);
  const auto& s = env.state();
  CHECK(s.velocities(0, 0) == Approx(3));
  CHECK(s.velocities(0, 1) == Approx(-4));
  CHECK(s.positions(0, 0) == Approx(103));
  CHECK(s.velocities(1, 0) == Approx(10 / std::sqrt(2.0)));
  CHECK(s.velocities(1, 1) == Approx(10 / std::sqrt(2.0)));
  CHECK(s.velocities(2, 0) == 0.0);
  CHECK(s.velocities(2, 1) == 0.0);
  CHECK(r.info(0, spa::kInfoForce) == Approx(0.25));
  CHECK(r.info(1, spa::kInfoForce) == Approx(0.5));
  CHECK(r.info(2, spa::kInfoForce) == 0.0);
  CHECK(r.reward_terms(1, spa::kStab) == Approx(-0.5));
  // out-of-box components are clipped first: (3, -9) acts as (1, -1)
  FlockingEnv clipped(c), inside(c);
  const auto state = hand_state(clipped.model(), {{100, 100}, {200, 200}, {300, 100}},
                                {kZero, kZero, kZero}, target);
  clipped.set_state(state);
  inside.set_state(state);
  AgentArray big(3, 2), unit(3, 2);
  big << 3.0, -9.0, 0.0, 0.0, 0.0, 0.0;
  unit << 1.0, -1.0, 0.0, 0.0, 0.0, 0.0;
  clipped.step(big);
  inside.step(unit);
  CHECK(clipped.state().velocities(0, 0) == inside.state().velocities(0, 0));
  CHECK(clipped.state().velocities(0, 1) == inside.state().velocities(0, 1));
}

TEST_CASE("speed is clipped to v_max after the velocity update", "[env]") {
  FlockingEnv env(small_config());
  env.set_state(hand_state(env.model(), {{100, 100}, {200, 200}, {300, 100}},
                           {{8, 0}, kZero, kZero}, {380, 380}));
  AgentArray a = coast(3);
  a.row(0) << 1.0, 0.5;  // +10 px/step up: v = (8, 10), |v| = sqrt(164) = 12.806
  env.step(a);
  const auto& s = env.state();
  // rescaled to 10: (8, 10) * 10 / sqrt(164) = (6.24695, 7.80869)
  CHECK(s.velocities(0, 0) == Approx(80 / std::sqrt(164.0)));
  CHECK(s.velocities(0, 1) == Approx(100 / std::sqrt(164.0)));
  CHECK(s.positions(0, 0) == Approx(100 + 80 / std::sqrt(164.0)));
  CHECK(s.positions(0, 1) == Approx(100 + 100 / std::sqrt(164.0)));
}

TEST_CASE("bad actions throw invalid_argument and leave the state unchanged", "[env]") {
  FlockingEnv env(small_config());
  env.reset(1);
  const FlockingState before = env.state();
  AgentArray a = coast(3);
  a(1, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    env.step(a);
    FAIL("no throw");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("agent 1"));
    CHECK_THAT(e.what(), Catch::Contains("nan"));
  }
  a(1, 1) = 0;
  a(2, 0) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(env.step(a), Catch::Contains("agent 2") && Catch::Contains("inf"));
  CHECK_THROWS_AS(env.step(AgentArray::Zero(2, 2)), std::invalid_argument);
  CHECK_THROWS_WITH(env.step(AgentArray::Zero(3, 3)), Catch::Contains("[3, 3]"));
  CHECK((env.state().positions == before.positions).all());
  CHECK(env.state().t == 0);
}

TEST_CASE("step before reset and after the end throws logic_error", "[env]") {
  FlockingEnv env(small_config());
  CHECK_THROWS_AS(env.step(coast(3)), std::logic_error);
  // agent 0 coasting into the left wall: collision on the first step
  env.set_state(hand_state(env.model(), {{5, 300}, {200, 200}, {300, 100}},
                           {{-5, 0}, kZero, kZero}, {380, 380}));
  CHECK(env.step(coast(3)).outcome == code(Outcome::kCollision));
  CHECK_THROWS_AS(env.step(coast(3)), std::logic_error);
  env.reset(3);
  CHECK_NOTHROW(env.step(coast(3)));
}

// --- reward terms ---------------------------------------------------------------------------

TEST_CASE("r_trans, r_flock, r_step and the weighted sum", "[env][reward]") {
  FlockingEnv env(small_config());
  // agent 0 moves by (6, 8) toward the target (400, 500): d_tar 500 -> |(294, 392)| = 490
  // its flock centre (others) is (150, 150): d_f = |(50, 50)| = 70.7107 -> |(44, 42)| = 60.8276
  env.set_state(hand_state(env.model(), {{100, 100}, {100, 200}, {200, 100}},
                           {{6, 8}, kZero, kZero}, {400, 500}));
  const auto& r = env.step(coast(3));
  REQUIRE(r.outcome == code(Outcome::kRunning));
  CHECK(r.reward_terms(0, spa::kTrans) == Approx(10));
  CHECK(r.reward_terms(0, spa::kFlock) == Approx(std::sqrt(5000.0) - std::sqrt(3700.0)));
  CHECK(r.reward_terms(0, spa::kFlock) == Approx(9.883053));
  CHECK(r.reward_terms(0, spa::kCol) == 0.0);
  CHECK(r.reward_terms(0, spa::kCross) == 0.0);
  CHECK(r.reward_terms(0, spa::kStep) == -1.0);
  CHECK(r.reward_terms(0, spa::kStab) == 0.0);
  // (0.25 * 10 + 0.5 * 9.883053 - 1) / 36
  CHECK(r.rewards[0] == Approx((2.5 + 0.5 * 9.883053 - 1.0) / 36.0));
  // agent 1 stays: d_tar |(300, 300)| both times; its flock centre moves (150, 100) -> (153, 104):
  // d_f = |(50, -100)| = 111.8034 -> |(53, -96)| = 109.6586
  CHECK(r.reward_terms(1, spa::kTrans) == Approx(0).margin(1e-9));
  CHECK(r.reward_terms(1, spa::kFlock) == Approx(std::sqrt(12500.0) - std::sqrt(12025.0)));
  // flock distance after the move, in units: 60.8276 / 20
  CHECK(r.info(0, spa::kInfoFlockDistance) == Approx(std::sqrt(3700.0) / 20));
}

TEST_CASE("r_flock is zero inside th_f (the relu)", "[env][reward]") {
  FlockingEnv env(small_config());
  // agent 0's flock centre is (320, 320): d_f = |(20, 20)| = 28.28 < 30 before the move;
  // after moving by (-6, -8) to (294, 292): |(26, 28)| = sqrt(1460) = 38.2099
  env.set_state(hand_state(env.model(), {{300, 300}, {300, 340}, {340, 300}},
                           {{-6, -8}, kZero, kZero}, {380, 380}));
  const auto& r = env.step(coast(3));
  CHECK(r.reward_terms(0, spa::kFlock) == Approx(0.0 - (std::sqrt(1460.0) - 30.0)));
  CHECK(r.reward_terms(0, spa::kFlock) == Approx(-8.209946));
}

TEST_CASE("flock centre: others or all", "[env][reward]") {
  FlockingConfig c = small_config();
  const std::vector<Vector2d> pos = {{100, 100}, {100, 200}, {200, 100}};
  FlockingEnv others(c);
  others.set_state(hand_state(others.model(), pos, {kZero, kZero, kZero}, {380, 380}));
  // others: (150, 150), |(50, 50)| = 70.7107 px = 3.53553 units
  CHECK(others.step(coast(3)).info(0, spa::kInfoFlockDistance) == Approx(std::sqrt(5000.0) / 20));
  c.flock_centre = spa::FlockCentre::kAll;
  FlockingEnv all(c);
  all.set_state(hand_state(all.model(), pos, {kZero, kZero, kZero}, {380, 380}));
  // all: (133.33, 133.33), |(33.33, 33.33)| = 47.1405 px = 2.35702 units
  CHECK(all.step(coast(3)).info(0, spa::kInfoFlockDistance) == Approx(std::sqrt(2.0) * 100.0 / 3.0 / 20));
}

TEST_CASE("r_col from the smallest rangefinder reading, in px or units", "[env][reward]") {
  FlockingConfig c = small_config();
  c.proximity_unit = spa::ProximityUnit::kPx;  // SPEC 5 as written (the default is units)
  // agent 0 rests 10 px from the left wall, heading north (to the target at (10, 700)); its
  // 90-degree ray points west: reading 10 - 4 = 6 px < th_col = 10: r_col = 6 - 10 = -4 px
  const std::vector<Vector2d> pos = {{10, 360}, {200, 200}, {300, 100}};
  FlockingEnv px(c);
  px.set_state(hand_state(px.model(), pos, {kZero, kZero, kZero}, {10, 700}));
  const auto& r = px.step(coast(3));
  REQUIRE(r.outcome == code(Outcome::kRunning));
  CHECK(r.reward_terms(0, spa::kCol) == Approx(-4));
  CHECK(r.reward_terms(1, spa::kCol) == 0.0);
  CHECK(r.rewards[0] == Approx((40.0 * -4.0 - 1.0) / 36.0 + 0.25 * r.reward_terms(0, spa::kTrans) / 36.0 +
                               0.5 * r.reward_terms(0, spa::kFlock) / 36.0));
  c.proximity_unit = spa::ProximityUnit::kUnits;
  FlockingEnv units(c);
  units.set_state(hand_state(units.model(), pos, {kZero, kZero, kZero}, {10, 700}));
  CHECK(units.step(coast(3)).reward_terms(0, spa::kCol) == Approx(-0.2));
}

TEST_CASE("r_cross sums d_ij - th_cross over the close agents", "[env][reward]") {
  FlockingConfig c = small_config();
  c.proximity_unit = spa::ProximityUnit::kPx;
  // d01 = 15, d02 = 12, d12 = |(12, -15)| = sqrt(369) = 19.2094, all < 20, none < 8
  const std::vector<Vector2d> pos = {{300, 300}, {300, 315}, {312, 300}};
  FlockingEnv px(c);
  px.set_state(hand_state(px.model(), pos, {kZero, kZero, kZero}, {380, 380}));
  const auto& r = px.step(coast(3));
  REQUIRE(r.outcome == code(Outcome::kRunning));
  CHECK(r.reward_terms(0, spa::kCross) == Approx((15 - 20) + (12 - 20)));
  CHECK(r.reward_terms(1, spa::kCross) == Approx((15 - 20) + (std::sqrt(369.0) - 20)));
  CHECK(r.reward_terms(2, spa::kCross) == Approx((12 - 20) + (std::sqrt(369.0) - 20)));
  CHECK(r.reward_terms(2, spa::kCross) == Approx(-8.790627));
  c.proximity_unit = spa::ProximityUnit::kUnits;
  FlockingEnv units(c);
  units.set_state(hand_state(units.model(), pos, {kZero, kZero, kZero}, {380, 380}));
  CHECK(units.step(coast(3)).reward_terms(0, spa::kCross) == Approx(-13.0 / 20));
}

TEST_CASE("terminal_only pays r_col and r_cross only on the terminating step", "[env][reward]") {
  FlockingConfig c = small_config();
  c.proximity_unit = spa::ProximityUnit::kPx;
  c.proximity_penalty = spa::ProximityPenalty::kTerminalOnly;
  FlockingEnv env(c);
  // the r_cross layout above, still running: nothing is paid
  env.set_state(hand_state(env.model(), {{300, 300}, {300, 315}, {312, 300}},
                           {kZero, kZero, kZero}, {380, 380}));
  const auto& r = env.step(coast(3));
  REQUIRE(r.outcome == code(Outcome::kRunning));
  CHECK(r.reward_terms(0, spa::kCross) == 0.0);
  // agents 0 and 1 6 px apart: crossing; agent 0 pays 6 - 20 = -14 px
  env.set_state(hand_state(env.model(), {{300, 300}, {306, 300}, {200, 200}},
                           {kZero, kZero, kZero}, {380, 380}));
  const auto& t = env.step(coast(3));
  REQUIRE(t.outcome == code(Outcome::kCrossing));
  CHECK(t.reward_terms(0, spa::kCross) == Approx(-14));
  CHECK(t.reward_terms(2, spa::kCross) == 0.0);
}

// --- termination ----------------------------------------------------------------------------

TEST_CASE("termination precedence: collision > crossing > success > timeout", "[env][termination]") {
  FlockingEnv env(small_config());
  const auto& m = env.model();

  SECTION("collision and crossing in one step: collision") {
    // agent 0 coasts from x = 6 to x = 2: its disc reaches past the wall; agents 1, 2 are 5 px apart
    env.set_state(hand_state(m, {{6, 300}, {300, 300}, {305, 300}}, {{-4, 0}, kZero, kZero},
                             {380, 380}));
    const auto& r = env.step(coast(3));
    CHECK(r.outcome == code(Outcome::kCollision));
    CHECK(r.terminated);
    CHECK_FALSE(r.truncated);
  }
  SECTION("crossing and success in one step: crossing") {
    // all within d_arr = 60 of the target (300, 300); agents 0 and 1 are 5 px < 8 px apart
    env.set_state(hand_state(m, {{300, 300}, {305, 300}, {300, 340}}, {kZero, kZero, kZero},
                             {300, 300}));
    CHECK(env.step(coast(3)).outcome == code(Outcome::kCrossing));
  }
  SECTION("success on the last step: success, not timeout") {
    FlockingState s = hand_state(m, {{300, 300}, {330, 300}, {300, 340}}, {kZero, kZero, kZero},
                                 {300, 300});
    s.t = m.episode_steps - 1;
    env.set_state(s);
    const auto& r = env.step(coast(3));
    CHECK(r.outcome == code(Outcome::kSuccess));
    CHECK(r.t == 100);
    CHECK(r.terminated);
    CHECK_FALSE(r.truncated);
  }
  SECTION("the last step without an event: timeout, a truncation") {
    FlockingState s = hand_state(m, {{100, 100}, {200, 200}, {300, 100}}, {kZero, kZero, kZero},
                                 {380, 380});
    s.t = m.episode_steps - 1;
    env.set_state(s);
    const auto& r = env.step(coast(3));
    CHECK(r.outcome == code(Outcome::kTimeout));
    CHECK(r.truncated);
    CHECK_FALSE(r.terminated);
  }
  SECTION("success needs every agent within d_arr") {
    // agent 2 at 61 px from the target
    env.set_state(hand_state(m, {{300, 300}, {330, 300}, {300, 361}}, {kZero, kZero, kZero},
                             {300, 300}));
    CHECK(env.step(coast(3)).outcome == code(Outcome::kRunning));
  }
  SECTION("a disc touching a wall or an obstacle is not a collision; overlapping is") {
    FlockingState s = hand_state(m, {{4, 300}, {200, 200}, {300, 100}}, {kZero, kZero, kZero},
                                 {380, 380});
    CHECK_FALSE(spa::agent_collides(m, s, 0));
    s.positions(0, 0) = 3.9;
    CHECK(spa::agent_collides(m, s, 0));
    // the disc obstacle at (620, 620), r 20: touching at 24 px, overlapping at 23.9
    s.positions.row(0) << 620, 644;
    CHECK_FALSE(spa::agent_collides(m, s, 0));
    s.positions.row(0) << 620, 643.9;
    CHECK(spa::agent_collides(m, s, 0));
    // the square obstacle [600, 640] x [80, 120]: face at x = 596 + 4
    s.positions.row(0) << 596, 100;
    CHECK_FALSE(spa::agent_collides(m, s, 0));
    s.positions.row(0) << 596.1, 100;
    CHECK(spa::agent_collides(m, s, 0));
  }
  SECTION("crossing is strict at 2 agent radii") {
    env.set_state(hand_state(m, {{200, 300}, {208, 300}, {300, 100}}, {kZero, kZero, kZero},
                             {380, 380}));
    CHECK(env.step(coast(3)).outcome == code(Outcome::kRunning));
    env.set_state(hand_state(m, {{200, 300}, {207.9, 300}, {300, 100}}, {kZero, kZero, kZero},
                             {380, 380}));
    CHECK(env.step(coast(3)).outcome == code(Outcome::kCrossing));
  }
}

// --- observations ---------------------------------------------------------------------------

TEST_CASE("observation layout: target, others, rays, velocity", "[env][obs]") {
  FlockingEnv env(small_config());
  const auto& m = env.model();
  REQUIRE(m.obs_dim == 15);
  FlockingState s = hand_state(m, {{100, 200}, {172, 272}, {28, 128}}, {{5, 0}, kZero, kZero},
                               {460, 560});
  // agent 0 heads east; a disc 50 px ahead (r 20) and a square [90, 110] x [140, 160] below it
  s.disc_centres.row(0) << 150, 200;
  s.square_centres.row(0) << 100, 150;
  s.square_half_sides[0] = 10;
  const AgentArray& obs = env.set_state(s);
  REQUIRE(obs.rows() == 3);
  REQUIRE(obs.cols() == 15);
  // 1. target minus own centre over 720: (360, 360) / 720
  CHECK(obs(0, 0) == Approx(0.5));
  CHECK(obs(0, 1) == Approx(0.5));
  // 2. other agents in index order: agent 1 (72, 72) / 720, agent 2 (-72, -72) / 720
  CHECK(obs(0, 2) == Approx(0.1));
  CHECK(obs(0, 3) == Approx(0.1));
  CHECK(obs(0, 4) == Approx(-0.1));
  CHECK(obs(0, 5) == Approx(-0.1));
  // agent 1 sees agent 0 then agent 2
  CHECK(obs(1, 2) == Approx(-0.1));
  CHECK(obs(1, 4) == Approx(-0.2));
  CHECK(obs(1, 5) == Approx(-0.2));
  // 3. rays at -90 ... 90 from east: -90 points south to the square's top face y = 160:
  //    40 - 4 = 36 px, 36 / 80 = 0.45; 0 deg hits the disc at x = 130: 30 - 4 = 26, 0.325;
  //    the other rays miss everything within 84 px (walls are >= 100 px away)
  const double expected_rays[7] = {0.45, 1, 1, 0.325, 1, 1, 1};
  for (int k = 0; k < 7; ++k) {
    INFO("ray " << k);
    CHECK(obs(0, 6 + k) == Approx(expected_rays[k]));
  }
  // 4. velocity over v_max: (5, 0) / 10
  CHECK(obs(0, 13) == Approx(0.5));
  CHECK(obs(0, 14) == 0.0);
  CHECK(obs(1, 13) == 0.0);
  // the spec's bounds
  const auto& spec = env.observation_spec();
  REQUIRE(spec.dim() == 15);
  CHECK(spec.low[6] == 0.0);
  CHECK(spec.high[6] == 1.0);
  CHECK(spec.low[0] == -1.0);
  CHECK(env.action_spec().dim() == 2);
}

TEST_CASE("heading: velocity direction, or the target when at rest; walls are seen", "[env][obs]") {
  FlockingEnv env(small_config());
  const auto& m = env.model();
  // at rest 10 px from the left wall, the target due north: rays 4, 5, 6 (30, 60, 90 deg) point
  // north-west, west-north-west and west: 10 / sin(30) = 20, 10 / cos(30) = 11.547, 10 px from
  // the centre, minus the 4 px radius, over 80
  FlockingState s = hand_state(m, {{10, 360}, {200, 200}, {300, 100}}, {kZero, kZero, kZero},
                               {10, 700});
  const AgentArray& obs = env.set_state(s);
  const Vector2d h = spa::heading(m, s, 0);
  CHECK(h.x() == Approx(0).margin(1e-12));
  CHECK(h.y() == Approx(1));
  const double expected_rays[7] = {1, 1, 1, 1, 16.0 / 80, (10 / std::cos(M_PI / 6) - 4) / 80, 6.0 / 80};
  for (int k = 0; k < 7; ++k) {
    INFO("ray " << k);
    CHECK(obs(0, 6 + k) == Approx(expected_rays[k]));
  }
  // below 1e-6 px/step the target still decides; above it the velocity does
  s.velocities.row(0) << 9e-7, 0;
  CHECK(spa::heading(m, s, 0).y() == Approx(1));
  s.velocities.row(0) << 0, -2e-6;
  CHECK(spa::heading(m, s, 0).y() == Approx(-1));
  s.velocities.row(0) << 3, 4;
  CHECK(spa::heading(m, s, 0).x() == Approx(0.6));
  CHECK(spa::heading(m, s, 0).y() == Approx(0.8));
  // diagonal target from (100, 100) to (460, 460)
  s.positions.row(1) << 100, 100;
  s.target = {460, 460};
  CHECK(spa::heading(m, s, 1).x() == Approx(std::sqrt(0.5)));
}

TEST_CASE("rays read 0 from inside an obstacle and cap at d_detect", "[env][obs]") {
  FlockingEnv env(small_config());
  const auto& m = env.model();
  FlockingState s = hand_state(m, {{620, 630}, {620, 110}, {300, 100}}, {kZero, kZero, kZero},
                               {380, 380});
  const AgentArray& obs = env.set_state(s);
  for (int k = 0; k < 7; ++k) {
    CHECK(obs(0, 6 + k) == 0.0);  // inside the disc
    CHECK(obs(1, 6 + k) == 0.0);  // inside the square
    CHECK(obs(2, 6 + k) == 1.0);  // nothing within 84 px
  }
  // a surface distance exactly d_detect reads 1: a disc 80 + 4 + 20 px ahead
  s.positions.row(2) << 300, 300;
  s.velocities.row(2) << 1, 0;
  s.disc_centres.row(0) << 404, 300;
  CHECK(env.set_state(s)(2, 9) == Approx(1.0));
  s.disc_centres.row(0) << 403, 300;
  CHECK(env.set_state(s)(2, 9) == Approx(79.0 / 80));
}

// --- reset ----------------------------------------------------------------------------------

TEST_CASE("reset is a pure function of the seed", "[env][reset]") {
  FlockingEnv a;
  FlockingEnv b;
  a.reset(5);
  a.step(zero_thrust(a));
  a.reset(42);
  b.reset(42);
  const auto& sa = a.state();
  const auto& sb = b.state();
  CHECK((sa.positions == sb.positions).all());
  CHECK((sa.disc_centres == sb.disc_centres).all());
  CHECK((sa.disc_radii == sb.disc_radii).all());
  CHECK((sa.square_centres == sb.square_centres).all());
  CHECK((sa.square_half_sides == sb.square_half_sides).all());
  CHECK(sa.target == sb.target);
  CHECK(sa.t == 0);
  CHECK((a.last_result().observations == b.last_result().observations).all());
  const FlockingState other = spa::reset_state(a.model(), 43);
  CHECK((other.positions != sa.positions).any());
  CHECK((other.disc_centres != sa.disc_centres).any());
  CHECK(other.target != sa.target);
}

TEST_CASE("reset constraints hold over many seeds", "[env][reset]") {
  FlockingEnv env;
  const auto& m = env.model();
  namespace geo = spa::geometry;
  REQUIRE(m.num_discs == 5);
  REQUIRE(m.num_squares == 5);
  std::set<int> edges;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    env.reset(seed);
    const auto& s = env.state();
    INFO("seed " << seed);
    REQUIRE(s.positions.rows() == 3);
    REQUIRE(s.disc_radii.size() == 5);
    REQUIRE(s.square_half_sides.size() == 5);
    CHECK((s.velocities == 0.0).all());
    // target: 20 px inside one edge, 20 .. 700 px along it
    const bool bottom = s.target.y() == 20, top = s.target.y() == 700;
    const bool left = s.target.x() == 20, right = s.target.x() == 700;
    CHECK((bottom || top || left || right));
    edges.insert(bottom ? 0 : right ? 1 : top ? 2 : 3);
    CHECK(s.target.minCoeff() >= 20);
    CHECK(s.target.maxCoeff() <= 700);
    // spawn disc (30 px + 4 px bodies) inside the map; agents in it, 20 px apart
    CHECK(geo::disc_inside_map(s.spawn_centre, 34, 720));
    for (int i = 0; i < 3; ++i) {
      const Vector2d p(s.positions(i, 0), s.positions(i, 1));
      CHECK((p - s.spawn_centre).norm() <= 30 + 1e-9);
      for (int j = i + 1; j < 3; ++j)
        CHECK((p - Vector2d(s.positions(j, 0), s.positions(j, 1))).norm() >= 20);
    }
    // obstacles: sizes in [60, 100] px, inside the map, >= 40 px from the spawn bodies' disc,
    // not touching the target, not overlapping each other
    for (int k = 0; k < 5; ++k) {
      const Vector2d c(s.disc_centres(k, 0), s.disc_centres(k, 1));
      const double r = s.disc_radii[k];
      CHECK(r >= 30);
      CHECK(r <= 50);
      CHECK(geo::disc_inside_map(c, r, 720));
      CHECK((c - s.spawn_centre).norm() - r - 34 >= 40);
      CHECK(geo::point_square_distance(c, s.target, 1.5) > r);
      for (int j = 0; j < k; ++j)
        CHECK_FALSE(geo::discs_overlap(c, r, {s.disc_centres(j, 0), s.disc_centres(j, 1)},
                                       s.disc_radii[j]));
    }
    for (int k = 0; k < 5; ++k) {
      const Vector2d c(s.square_centres(k, 0), s.square_centres(k, 1));
      const double h = s.square_half_sides[k];
      CHECK(h >= 30);
      CHECK(h <= 50);
      CHECK(geo::square_inside_map(c, h, 720));
      CHECK(geo::point_square_distance(s.spawn_centre, c, h) - 34 >= 40);
      CHECK_FALSE(geo::squares_overlap(c, h, s.target, 1.5 + 1e-9));
      for (int j = 0; j < 5; ++j)
        CHECK_FALSE(geo::disc_square_overlap({s.disc_centres(j, 0), s.disc_centres(j, 1)},
                                             s.disc_radii[j], c, h));
      for (int j = 0; j < k; ++j)
        CHECK_FALSE(geo::squares_overlap(c, h, {s.square_centres(j, 0), s.square_centres(j, 1)},
                                         s.square_half_sides[j]));
    }
    // the first observation is of the spawn: no agent starts in contact with anything
    CHECK(spa::classify_outcome(m, s) != Outcome::kCollision);
    CHECK(spa::classify_outcome(m, s) != Outcome::kCrossing);
  }
  CHECK(edges.size() == 4);
}

TEST_CASE("more agents: the spawn disc, d_arr and th_f grow with n", "[env][reset]") {
  namespace geo = spa::geometry;
  for (const int n : {6, 9, 12}) {
    FlockingConfig c;
    c.num_agents = n;
    FlockingEnv env(c);
    const auto& m = env.model();
    INFO("n = " << n);
    CHECK(m.spawn_radius == n / 2.0 * 20);  // n/2 units of 20 px
    CHECK(m.arrival_distance == n * 20.0);  // d_arr = n units
    CHECK(m.flock_threshold == n / 2.0 * 20);  // th_f = n/2 units
    CHECK(env.observation_spec().dim() == 2 + 2 * (n - 1) + 7 + 2);
    for (std::uint64_t seed = 0; seed < 100; ++seed) {
      env.reset(seed);
      const auto& s = env.state();
      REQUIRE(s.positions.rows() == n);
      CHECK(geo::disc_inside_map(s.spawn_centre, m.spawn_radius + 4, 720));
      for (int i = 0; i < n; ++i) {
        const Vector2d p(s.positions(i, 0), s.positions(i, 1));
        CHECK((p - s.spawn_centre).norm() <= m.spawn_radius + 1e-9);
        for (int j = i + 1; j < n; ++j)
          CHECK((p - Vector2d(s.positions(j, 0), s.positions(j, 1))).norm() >= 20);
      }
      CHECK(spa::classify_outcome(m, s) != Outcome::kCollision);
      CHECK(spa::classify_outcome(m, s) != Outcome::kCrossing);
    }
  }
}

TEST_CASE("an impossible obstacle set throws runtime_error naming the limit", "[env][reset]") {
  FlockingConfig c;
  c.num_obstacles = 200;  // 100 discs of >= 3 units cannot fit with 100 squares in 36 x 36
  c.obstacle_max_draws = 50;
  c.obstacle_max_restarts = 3;
  // validate() refuses it up front (flocking_config_test); reset's own limit is still there for a
  // layout that passes the probe and fails some later seed
  CHECK_THROWS_WITH(FlockingEnv(c), Catch::Contains("invalid env.num_obstacles = 200"));
  const auto model = spa::FlockingModel::from_checked_config(c);
  CHECK_THROWS_WITH(spa::reset_state(model, 0), Catch::Contains("env.obstacle_max_restarts"));
}

// --- buffers, clone, determinism ------------------------------------------------------------

TEST_CASE("the step result buffers are reused, and clone is independent", "[env]") {
  FlockingEnv env;
  env.reset(11);
  const double* obs = env.last_result().observations.data();
  const double* rew = env.last_result().rewards.data();
  for (int t = 0; t < 5; ++t) {
    const auto& r = env.step(zero_thrust(env));
    CHECK(r.observations.data() == obs);
    CHECK(r.rewards.data() == rew);
    if (r.terminated || r.truncated) break;
  }
  auto copy = env.clone();
  CHECK(copy->num_agents() == 3);
  CHECK(copy->max_episode_steps() == 100);
  const AgentArray o1 = copy->reset(99);
  env.reset(99);
  CHECK((o1 == env.last_result().observations).all());
}

namespace {

// FNV-1a over the bytes of a double array
void fnv1a(std::uint64_t& h, const double* data, Eigen::Index count) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  for (std::size_t b = 0; b < static_cast<std::size_t>(count) * sizeof(double); ++b) {
    h ^= bytes[b];
    h *= 0x100000001b3ULL;
  }
}

}  // namespace

TEST_CASE("determinism: a fixed seed and action sequence give a fixed hash", "[env][determinism]") {
  // Episodes from seeds 7, 8, ...; actions u ~ U[-1.2, 1.2)^2 from Rng(99) (so clipping and
  // wrapping are exercised); 2000 steps; FNV-1a over every observation, reward and reward term.
  // The constant was printed by this test once (its INFO line; x86-64, glibc 2.36 libm, g++ 12.2
  // -O3, 99 episodes); a change means the simulation changed, or the platform's libm rounds
  // cos/sin/sqrt differently. The config is SPEC 5's literal px reading, the default when the
  // constant was printed (the default became units later; the hash covers the same simulation).
  FlockingConfig literal;
  literal.proximity_unit = spa::ProximityUnit::kPx;
  literal.action_mode = spa::ActionMode::kPolar;
  FlockingEnv env(literal);
  spa::Rng rng(99);
  std::uint64_t seed = 7;
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const AgentArray& first = env.reset(seed);
  fnv1a(h, first.data(), first.size());
  AgentArray a(3, 2);
  int episodes = 1;
  for (int step = 0; step < 2000; ++step) {
    for (int i = 0; i < 3; ++i) a.row(i) << rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2);
    const auto& r = env.step(a);
    fnv1a(h, r.observations.data(), r.observations.size());
    fnv1a(h, r.rewards.data(), r.rewards.size());
    fnv1a(h, r.reward_terms.data(), r.reward_terms.size());
    if (r.terminated || r.truncated) {
      const AgentArray& o = env.reset(++seed);
      fnv1a(h, o.data(), o.size());
      ++episodes;
    }
  }
  INFO("hash 0x" << std::hex << h << std::dec << " over " << episodes << " episodes");
  CHECK(episodes > 10);
  CHECK(h == 0x4a5a7aa6833cf799ULL);
}

TEST_CASE("flocking env: reward terms are in SPEC section 5's order", "[flocking_env]") {
  const auto& names = spa::reward_term_names();
  REQUIRE(names.size() == 6);
  CHECK(names[spa::kTrans] == "trans");
  CHECK(names[spa::kFlock] == "flock");
  CHECK(names[spa::kCol] == "col");
  CHECK(names[spa::kCross] == "cross");
  CHECK(names[spa::kStep] == "step");
  CHECK(names[spa::kStab] == "stab");
}

TEST_CASE("neighbours: the k nearest, nearest first, with relative velocity and a presence flag",
          "[env][obs][neighbours]") {
  FlockingConfig c = small_config();
  c.num_agents = 4;
  c.neighbours = 2;
  FlockingEnv env(c);
  const auto& m = env.model();
  // target 2, others 2 x 5, rays 7, velocity 2: the size no longer depends on n
  REQUIRE(m.obs_dim == 21);
  REQUIRE(env.observation_spec().slice("others").size == 10);
  REQUIRE(env.observation_spec().slice("rays").offset == 12);
  // from agent 0 at (100, 200): agent 2 is 36 px away, agents 1 and 3 both 101.8 px (a tie:
  // the lower index first), so agent 0 sees 2 then 1; v_max = 10 px/step
  FlockingState s = hand_state(m, {{100, 200}, {172, 272}, {100, 236}, {28, 128}},
                               {{5, 0}, {0, 10}, {-5, 0}, kZero}, {460, 560});
  const AgentArray& obs = env.set_state(s);
  REQUIRE(obs.cols() == 21);
  // entry 0: agent 2, offset (0, 36) / 720, relative velocity (-10, 0) / (2 * 10), present
  CHECK(obs(0, 2) == Approx(0.0).margin(1e-15));
  CHECK(obs(0, 3) == Approx(0.05));
  CHECK(obs(0, 4) == Approx(-0.5));
  CHECK(obs(0, 5) == Approx(0.0).margin(1e-15));
  CHECK(obs(0, 6) == 1.0);
  // entry 1: agent 1, offset (72, 72) / 720, relative velocity (-5, 10) / 20
  CHECK(obs(0, 7) == Approx(0.1));
  CHECK(obs(0, 8) == Approx(0.1));
  CHECK(obs(0, 9) == Approx(-0.25));
  CHECK(obs(0, 10) == Approx(0.5));
  CHECK(obs(0, 11) == 1.0);
  // agent 3 at (28, 128) sees agent 0 (101.8 px) before agent 2 (129.8 px)
  CHECK(obs(3, 2) == Approx(0.1));
  CHECK(obs(3, 3) == Approx(0.1));
  CHECK(obs(3, 7) == Approx(0.1));
  CHECK(obs(3, 8) == Approx(0.15));
  // velocity stays last
  CHECK(obs(0, 19) == Approx(0.5));
}

TEST_CASE("neighbours: fewer others than k are padded with zeros, presence 0", "[env][obs][neighbours]") {
  FlockingConfig c = small_config();
  c.neighbours = 4;  // 3 agents: two others, two padding entries
  FlockingEnv env(c);
  FlockingState s = hand_state(env.model(), {{100, 200}, {172, 272}, {28, 128}},
                               {{5, 0}, kZero, kZero}, {460, 560});
  const AgentArray& obs = env.set_state(s);
  REQUIRE(obs.cols() == 2 + 20 + 7 + 2);
  CHECK(obs(0, 6) == 1.0);
  CHECK(obs(0, 11) == 1.0);
  for (int col = 12; col < 22; ++col) CHECK(obs(0, col) == 0.0);
  // the agents' indices do not matter: swapping two others (at distinct distances) leaves agent
  // 0's entries as they are
  FlockingState t = hand_state(env.model(), {{100, 200}, {28, 118}, {172, 272}},
                               {{5, 0}, kZero, kZero}, {460, 560});
  const AgentArray obs_t = env.set_state(t);
  FlockingState u = hand_state(env.model(), {{100, 200}, {172, 272}, {28, 118}},
                               {{5, 0}, kZero, kZero}, {460, 560});
  const AgentArray obs_u = env.set_state(u);
  for (int col = 2; col < 22; ++col) CHECK(obs_t(0, col) == obs_u(0, col));
}

TEST_CASE("neighbours: the env says who is in each record, and declares the set", "[env][obs][neighbours]") {
  FlockingConfig c = small_config();
  c.num_agents = 4;
  c.neighbours = 2;
  FlockingEnv env(c);
  const auto set = env.observation_spec().set_slice();
  CHECK(set.name == "others");
  CHECK(set.members == 2);
  CHECK(set.member_size() == 5);
  // the state of the test above: agent 0 sees 2 then 1 (a tie broken by index), agent 3 sees 0, 2
  FlockingState s = hand_state(env.model(), {{100, 200}, {172, 272}, {100, 236}, {28, 128}},
                               {{5, 0}, {0, 10}, {-5, 0}, kZero}, {460, 560});
  env.set_state(s);
  std::vector<int> ids;
  env.observed_neighbours(ids);
  REQUIRE(ids.size() == 8);
  CHECK(ids[0] == 2);
  CHECK(ids[1] == 1);
  CHECK(ids[6] == 0);
  CHECK(ids[7] == 2);
  // every record's offset is that agent's: ids and observation agree after a reset and steps
  env.reset(5);
  AgentArray still = AgentArray::Zero(4, 2);
  for (int step = 0; step < 3; ++step) {
    const AgentArray& obs = step == 0 ? env.last_result().observations : env.step(still).observations;
    env.observed_neighbours(ids);
    const auto& st = env.state();
    for (int i = 0; i < 4; ++i)
      for (int e = 0; e < 2; ++e) {
        const int j = ids[i * 2 + e];
        REQUIRE(j >= 0);
        CHECK(obs(i, 2 + 5 * e) == Approx((st.positions(j, 0) - st.positions(i, 0)) / env.model().map));
      }
  }
  // padding is -1; without env.neighbours there is no set and no ids
  c.num_agents = 3;
  c.neighbours = 4;
  FlockingEnv padded(c);
  padded.reset(1);
  padded.observed_neighbours(ids);
  REQUIRE(ids.size() == 12);
  CHECK(ids[2] == -1);
  CHECK(ids[3] == -1);
  c.neighbours = 0;
  FlockingEnv plain(c);
  plain.reset(1);
  plain.observed_neighbours(ids);
  CHECK(ids.empty());
  CHECK(plain.observation_spec().set_slice().members == 0);
}

TEST_CASE("pair search: the cell grid gives the all-pairs search's bits", "[env][pair_search]") {
  // whole episodes of random actions from the same seeds under both searches: every
  // observation, reward, reward term, info entry, outcome and neighbour id equal, at n where the
  // crossings and close pairs that r_cross and the neighbour ranking read are common
  for (const int n : {3, 12, 24, 48})
    for (const int k : {0, 4}) {
      FlockingConfig c;
      c.num_agents = n;
      c.neighbours = k;
      c.pair_search = spa::PairSearch::kAllPairs;
      FlockingEnv all(c);
      c.pair_search = spa::PairSearch::kCellGrid;
      FlockingEnv grid(c);
      REQUIRE_FALSE(all.model().cell_grid);
      REQUIRE(grid.model().cell_grid);
      spa::Rng rng(static_cast<std::uint64_t>(31 * n + k));
      const int d = all.action_spec().dim();
      AgentArray a(n, d);
      std::vector<int> ids_all, ids_grid;
      int crossing_terms = 0, steps = 0;
      for (std::uint64_t seed = 0; seed < 12; ++seed) {
        INFO("n = " << n << ", k = " << k << ", seed " << seed);
        REQUIRE((all.reset(seed) == grid.reset(seed)).all());
        for (bool done = false; !done;) {
          for (int i = 0; i < n; ++i)
            for (int q = 0; q < d; ++q) a(i, q) = rng.uniform(-1.0, 1.0);
          const auto& ra = all.step(a);
          const auto& rg = grid.step(a);
          ++steps;
          REQUIRE((ra.observations == rg.observations).all());
          REQUIRE((ra.rewards == rg.rewards).all());
          REQUIRE((ra.reward_terms == rg.reward_terms).all());
          REQUIRE((ra.info == rg.info).all());
          REQUIRE(ra.outcome == rg.outcome);
          all.observed_neighbours(ids_all);
          grid.observed_neighbours(ids_grid);
          REQUIRE(ids_all == ids_grid);
          std::vector<int> fresh;  // the env's ids are those of its observation, not a stale search
          spa::observed_neighbours(grid.model(), grid.state(), fresh);
          REQUIRE(fresh == ids_grid);
          crossing_terms += (ra.reward_terms.col(spa::kCross) != 0.0).count();
          done = ra.terminated || ra.truncated;
        }
      }
      INFO("n = " << n << ": " << crossing_terms << " nonzero r_cross over " << steps << " steps");
      if (n >= 12) CHECK(crossing_terms > 0);  // the pair terms were exercised
    }
  // auto takes the grid from kCellGridFrom agents on
  FlockingConfig c;
  CHECK_FALSE(FlockingEnv(c).model().cell_grid);
  c.num_agents = FlockingConfig::kCellGridFrom;
  CHECK(FlockingEnv(c).model().cell_grid);
  c.num_agents = FlockingConfig::kCellGridFrom - 1;
  CHECK_FALSE(FlockingEnv(c).model().cell_grid);
}

TEST_CASE("sequential spawn: agent by agent, each spaced from those before it", "[env][reset]") {
  // with nothing to reject (spacing 0) it draws the same points, from the same two uniforms per
  // agent in the same order, as one whole-set draw
  Eigen::ArrayX2d whole(5, 2), seq(5, 2);
  spa::Rng a(11), b(11);
  REQUIRE(spa::draw_agent_set(a, Vector2d(3.0, 4.0), 2.0, 0.0, whole));
  REQUIRE(spa::place_agents_sequentially(b, Vector2d(3.0, 4.0), 2.0, 0.0, 1, seq));
  CHECK((whole == seq).all());
  CHECK(a.next_u64() == b.next_u64());
  // two agents in a disc of radius 1 at the origin, spacing 1.5 (only near-opposite points
  // qualify): agent 1 is redrawn until it lies 1.5 from agent 0, inside the disc
  Eigen::ArrayX2d two(2, 2);
  spa::Rng r(5);
  REQUIRE(spa::place_agents_sequentially(r, Vector2d::Zero(), 1.0, 1.5 * 1.5, 1000, two));
  CHECK((two.row(0) - two.row(1)).matrix().norm() >= 1.5);
  CHECK(two.matrix().rowwise().norm().maxCoeff() <= 1.0);
  // an agent that finds no place: false after max_draws draws of it
  Eigen::ArrayX2d three(3, 2);
  spa::Rng q(5);
  CHECK_FALSE(spa::place_agents_sequentially(q, Vector2d::Zero(), 0.5, 1.5 * 1.5, 50, three));
  // 192 agents at the swarm density: spaced, inside the spawn disc, in the map, from any seed
  FlockingConfig c;
  c.num_agents = 192;
  c.neighbours = 4;
  FlockingEnv env(c);
  const auto& m = env.model();
  CHECK(m.spawn_sequential);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed);
    const auto& s = env.state();
    for (int i = 0; i < 192; ++i) {
      REQUIRE((s.positions.row(i).matrix().transpose() - s.spawn_centre).norm() <= m.spawn_radius);
      for (int j = i + 1; j < 192; ++j)
        REQUIRE(spa::squared_distance(s.positions, i, j) >= m.min_agent_spacing * m.min_agent_spacing);
    }
  }
  // up to area_scaling_from agents the default is still the whole-set draw (the same episodes)
  c.num_agents = 24;
  CHECK_FALSE(FlockingEnv(c).model().spawn_sequential);
}

TEST_CASE("48 agents end to end: the sqrt(n) arena, spawn, rays and pair terms", "[env][reset]") {
  FlockingConfig c;
  c.num_agents = 48;
  c.neighbours = 4;
  FlockingEnv env(c);
  const auto& m = env.model();
  // the n = 24 arena (36-unit map, spawn radius 12, d_arr 24) times sqrt(2), in px
  CHECK(m.map == Approx(36.0 * std::sqrt(2.0) * 20));
  CHECK(m.spawn_radius == Approx(12.0 * std::sqrt(2.0) * 20));
  CHECK(m.arrival_distance == Approx(24.0 * std::sqrt(2.0) * 20));
  CHECK(m.weight[spa::kStep] == Approx(1.0 / (36.0 * std::sqrt(2.0))));
  CHECK(env.observation_spec().dim() == 2 + 5 * 4 + 7 + 2);
  spa::Rng rng(3);
  const int d = env.action_spec().dim();
  AgentArray a(48, d);
  int outcomes[5] = {};
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    env.reset(seed);
    const auto& s = env.state();
    CHECK(spa::geometry::disc_inside_map(s.spawn_centre, m.spawn_radius + m.agent_radius, m.map));
    for (int i = 0; i < 48; ++i)
      for (int j = i + 1; j < 48; ++j)
        REQUIRE(spa::squared_distance(s.positions, i, j) >= m.min_agent_spacing * m.min_agent_spacing);
    for (bool done = false; !done;) {
      for (int i = 0; i < 48; ++i)
        for (int q = 0; q < d; ++q) a(i, q) = rng.uniform(-1.0, 1.0);
      const auto& r = env.step(a);
      REQUIRE(r.observations.allFinite());
      REQUIRE(r.rewards.allFinite());
      done = r.terminated || r.truncated;
      if (done) ++outcomes[r.outcome];
    }
  }
  CHECK(outcomes[static_cast<int>(Outcome::kCrossing)] > 0);  // random actions cross at 48
}
