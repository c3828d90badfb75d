// ApfPolicy: each SPEC 6 force on hand-built observations (SPEC 3 layout), the heading rule, the
// mapping into the normalised box, and the Policy interface.
//
// Defaults used throughout: n = 3 (obs dim 15), G = 36 units, d_detect = 4 units, v_max = 0.5
// units/step, unit = 20 px, F_max = 1 * 0.5 = 0.5; beta_nav = 1/3, d_arr = 3, beta_flock = 0.1,
// d_fs = 1, beta_col = 5, d_col = 1, beta_cross = 5, d_cross = 1, force_scale = 1.

#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "spa/apf/apf_policy.hpp"

using spa::AgentArray;
using spa::ApfConfig;
using spa::ApfForces;
using spa::ApfPolicy;
using spa::FlockCentre;
using spa::FlockingConfig;

namespace {

const double kPi = std::acos(-1.0);

// SPEC 2's polar actions, whose mapping these tests check (the default is cartesian)
FlockingConfig polar_env() {
  FlockingConfig c;
  c.action_mode = spa::ActionMode::kPolar;
  return c;
}

// Builds one agent's observation from quantities in units, normalised as the env does (SPEC 3).
// Starts with: target 10 units east, the two others 10 units north and south (so their mean is
// the agent itself: no flocking force, and no crossing force), every ray at its cap, v = 0.
struct ObsBuilder {
  explicit ObsBuilder(const FlockingConfig& env = polar_env())
      : env_(env), obs(env.observation_dim(), 0.0) {
    target(10.0, 0.0);
    for (int j = 0; j < env_.num_agents - 1; ++j) other(j, 0.0, (j % 2 == 0 ? 10.0 : -10.0));
    for (int k = 0; k < env_.num_rays; ++k) ray(k, env_.detect_range);
  }
  ObsBuilder& target(double x, double y) {
    obs[0] = x / env_.resolved_map_size();
    obs[1] = y / env_.resolved_map_size();
    return *this;
  }
  ObsBuilder& other(int j, double x, double y) {
    obs[2 + 2 * j] = x / env_.resolved_map_size();
    obs[3 + 2 * j] = y / env_.resolved_map_size();
    return *this;
  }
  ObsBuilder& ray(int k, double distance) {
    obs[2 + 2 * (env_.num_agents - 1) + k] = distance / env_.detect_range;
    return *this;
  }
  ObsBuilder& velocity(double vx, double vy) {
    obs[obs.size() - 2] = vx / env_.max_speed;
    obs[obs.size() - 1] = vy / env_.max_speed;
    return *this;
  }
  const double* data() const { return obs.data(); }

  FlockingConfig env_;
  std::vector<double> obs;
};

ApfPolicy make_policy(const ApfConfig& apf = ApfConfig(),
                      const FlockingConfig& env = polar_env()) {
  return ApfPolicy(apf, env);
}

void check_vec(const Eigen::Vector2d& v, double x, double y) {
  INFO("got (" << v.x() << ", " << v.y() << "), expected (" << x << ", " << y << ")");
  CHECK(v.x() == Approx(x).margin(1e-9));
  CHECK(v.y() == Approx(y).margin(1e-9));
}

struct Action {
  double u0, u1;
};

Action act(const ApfPolicy& policy, const ObsBuilder& b) {
  double a[2] = {0.0, 0.0};
  policy.act_one(b.data(), a);
  return {a[0], a[1]};
}

bool finite(const Eigen::Vector2d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

}  // namespace

TEST_CASE("apf: pure navigation far from the target saturates at d_arr", "[apf]") {
  const ApfPolicy policy = make_policy();
  ObsBuilder b;  // target 10 units east
  const ApfForces f = policy.apf_forces(b.data());
  // F_nav = 1/3 * min(10, 3) * (1, 0) = (1, 0); others' mean is (0, 0): no flock; nothing near
  check_vec(f.nav, 1.0, 0.0);
  check_vec(f.flock, 0.0, 0.0);
  check_vec(f.col, 0.0, 0.0);
  check_vec(f.cross, 0.0, 0.0);
  check_vec(policy.apf_force(b.data()), 1.0, 0.0);
  // magnitude min(1 * 1, 0.5) = 0.5 -> u0 = 2 * 0.5 / 0.5 - 1 = 1; angle 0 -> u1 = 0
  const Action a = act(policy, b);
  CHECK(a.u0 == Approx(1.0));
  CHECK(a.u1 == Approx(0.0).margin(1e-12));

  // target at (3, 4), 5 units away: 1/3 * 3 * (0.6, 0.8)
  b.target(3.0, 4.0);
  check_vec(policy.apf_force(b.data()), 0.6, 0.8);
}

TEST_CASE("apf: navigation inside d_arr is proportional to the distance", "[apf]") {
  const ApfPolicy policy = make_policy();
  ObsBuilder b;
  // target 2 units north: 1/3 * min(2, 3) = 2/3, pointing north
  b.target(0.0, 2.0);
  check_vec(policy.apf_force(b.data()), 0.0, 2.0 / 3.0);
  Action a = act(policy, b);
  CHECK(a.u0 == Approx(1.0));  // min(2/3, 0.5) = 0.5 -> clipped to F_max
  CHECK(a.u1 == Approx(0.5));  // atan2(2/3, 0) = pi/2 -> 0.5

  // target 1 unit east: |F| = 1/3 < F_max -> u0 = 2 * (1/3) / 0.5 - 1 = 1/3
  b.target(1.0, 0.0);
  check_vec(policy.apf_force(b.data()), 1.0 / 3.0, 0.0);
  a = act(policy, b);
  CHECK(a.u0 == Approx(1.0 / 3.0));
  CHECK(a.u1 == Approx(0.0).margin(1e-12));
}

TEST_CASE("apf: force_scale converts APF units into thrust before the clip", "[apf]") {
  ApfConfig apf;
  apf.force_scale = 0.6;
  const ApfPolicy policy = make_policy(apf);
  ObsBuilder b;
  // target 2 units north: |F| = 2/3 -> magnitude min(2/3 * 0.6, 0.5) = 0.4
  // -> u0 = 2 * 0.4 / 0.5 - 1 = 0.6
  b.target(0.0, 2.0);
  Action a = act(policy, b);
  CHECK(a.u0 == Approx(2.0 * 0.4 / 0.5 - 1.0));  // = 0.6
  CHECK(a.u1 == Approx(0.5));

  apf.force_scale = 0.25;
  const ApfPolicy quarter = make_policy(apf);
  // target 10 units east: |F| = 1 -> magnitude 0.25 -> u0 = 2 * 0.25 / 0.5 - 1 = 0
  b.target(10.0, 0.0);
  a = act(quarter, b);
  CHECK(a.u0 == Approx(0.0).margin(1e-12));
}

TEST_CASE("apf: magnitude is clipped at F_max = mass * max_accel", "[apf]") {
  const ApfPolicy policy = make_policy();
  double a[2];
  policy.force_to_action({100.0, 0.0}, a);
  CHECK(a[0] == 1.0);
  CHECK(a[1] == Approx(0.0).margin(1e-12));
  // |F| = 0.25 < 0.5: u0 = 2 * 0.25 / 0.5 - 1 = 0; angle -pi/2 -> -0.5
  policy.force_to_action({0.0, -0.25}, a);
  CHECK(a[0] == Approx(0.0).margin(1e-12));
  CHECK(a[1] == Approx(-0.5));

  // F_max = 2 * 0.5 = 1: |F| = 0.25 -> u0 = 2 * 0.25 / 1 - 1 = -0.5
  FlockingConfig heavy = polar_env();
  heavy.agent_mass = 2.0;
  const ApfPolicy heavy_policy = make_policy(ApfConfig(), heavy);
  heavy_policy.force_to_action({0.25, 0.0}, a);
  CHECK(a[0] == Approx(-0.5));
}

TEST_CASE("apf: the angle wraps into [-1, 1)", "[apf]") {
  const ApfPolicy policy = make_policy();
  double a[2];
  // exactly west: atan2(0, -1) = pi -> u1 = 1, wrapped to -1
  policy.force_to_action({-1.0, 0.0}, a);
  CHECK(a[1] == -1.0);
  // atan2(-0, -1) = -pi -> -1 directly
  policy.force_to_action({-1.0, -0.0}, a);
  CHECK(a[1] == -1.0);
  // just north of west stays just below 1
  policy.force_to_action({-1.0, 1e-9}, a);
  CHECK(a[1] < 1.0);
  CHECK(a[1] == Approx(1.0));
  policy.force_to_action({-1.0, 1.0}, a);  // 135 deg
  CHECK(a[1] == Approx(0.75));
  policy.force_to_action({-1.0, -1.0}, a);  // -135 deg
  CHECK(a[1] == Approx(-0.75));

  // through the observation: target 10 units west -> F_nav = (-1, 0) -> u1 = -1
  ObsBuilder b;
  b.target(-10.0, 0.0);
  const Action w = act(policy, b);
  CHECK(w.u0 == Approx(1.0));
  CHECK(w.u1 == -1.0);
}

TEST_CASE("apf: zero force gives zero thrust and angle 0", "[apf]") {
  const ApfPolicy policy = make_policy();
  double a[2];
  policy.force_to_action({0.0, 0.0}, a);
  CHECK(a[0] == -1.0);
  CHECK(a[1] == 0.0);
  // on the target, the others on the agent's own centre (no flock, no crossing direction)
  ObsBuilder b;
  b.target(0.0, 0.0).other(0, 0.0, 0.0).other(1, 0.0, 0.0);
  check_vec(policy.apf_force(b.data()), 0.0, 0.0);
  const Action z = act(policy, b);
  CHECK(z.u0 == -1.0);
  CHECK(z.u1 == 0.0);
}

TEST_CASE("apf: polar_abs gives (|F| / F_max, angle / pi), polar_vector (|F| / F_max, F / |F|)",
          "[apf]") {
  FlockingConfig env;
  env.action_mode = spa::ActionMode::kPolarAbs;
  const ApfPolicy policy = make_policy(ApfConfig(), env);
  ObsBuilder b(env);
  // target at (0.6, 0.8), 1 unit away: |F| = 1/3 of F_max = 0.5 -> u0 = 2/3, angle atan2(0.8, 0.6)
  b.target(0.6, 0.8);
  Action a = act(policy, b);
  CHECK(a.u0 == Approx(2.0 / 3.0));
  CHECK(a.u1 == Approx(std::atan2(0.8, 0.6) / kPi));
  double z[3] = {9, 9, 9};
  policy.force_to_action({0.0, 0.0}, z);
  CHECK(z[0] == 0.0);  // zero force is the centre of the box, not the saturation u0 = -1
  CHECK(z[1] == 0.0);

  env.action_mode = spa::ActionMode::kPolarVector;
  const ApfPolicy vec = make_policy(ApfConfig(), env);
  ObsBuilder bv(env);
  bv.target(0.6, 0.8);
  const AgentArray obs = Eigen::Map<const AgentArray>(bv.data(), 1, env.observation_dim());
  AgentArray out;
  ApfPolicy(vec).act(obs, out);
  REQUIRE(out.cols() == 3);
  CHECK(out(0, 0) == Approx(2.0 / 3.0));
  CHECK(out(0, 1) == Approx(0.6));
  CHECK(out(0, 2) == Approx(0.8));
  // beyond F_max: clipped, full thrust along the force
  vec.force_to_action({-3.0, 0.0}, z);
  CHECK(z[0] == Approx(1.0));
  CHECK(z[1] == Approx(-1.0));
  CHECK(z[2] == Approx(0.0).margin(1e-12));
  vec.force_to_action({0.0, 0.0}, z);
  CHECK((z[0] == 0.0 && z[1] == 0.0 && z[2] == 0.0));
}

TEST_CASE("apf: with env.action_mode = cartesian the action is (F_x, F_y) / F_max", "[apf]") {
  FlockingConfig env;
  env.action_mode = spa::ActionMode::kCartesian;
  const ApfPolicy policy = make_policy(ApfConfig(), env);
  ObsBuilder b(env);
  // target 1 unit east: F = (1/3, 0), below F_max = 0.5 -> u = (2/3, 0)
  b.target(1.0, 0.0);
  Action a = act(policy, b);
  CHECK(a.u0 == Approx(2.0 / 3.0));
  CHECK(a.u1 == Approx(0.0).margin(1e-12));
  // target at (0.6, 0.8), 1 unit away: F = (0.2, 0.2667), |F| = 1/3 -> u = (0.4, 0.5333)
  b.target(0.6, 0.8);
  a = act(policy, b);
  CHECK(a.u0 == Approx(0.4));
  CHECK(a.u1 == Approx(0.8 * 2.0 / 3.0));
  // target at (3, 4), 5 units away: F = (0.6, 0.8), |F| = 1 clipped to F_max along it
  b.target(3.0, 4.0);
  a = act(policy, b);
  CHECK(a.u0 == Approx(0.6));
  CHECK(a.u1 == Approx(0.8));
  // far target west: |F| = 1 is clipped to F_max: u = (-1, 0), exactly west with no wrap
  b.target(-10.0, 0.0);
  a = act(policy, b);
  CHECK(a.u0 == Approx(-1.0));
  CHECK(a.u1 == Approx(0.0).margin(1e-12));
  // no force: the origin of the box
  double z[2];
  policy.force_to_action({0.0, 0.0}, z);
  CHECK(z[0] == 0.0);
  CHECK(z[1] == 0.0);
}

TEST_CASE("apf: flocking switches on beyond d_fs with constant magnitude", "[apf]") {
  const ApfPolicy policy = make_policy();
  ObsBuilder b;
  // others at (0.99, +-0.5): mean (0.99, 0), d_f = 0.99 <= 1 -> off;
  // their own distances sqrt(0.99^2 + 0.25) = 1.109 > d_cross -> no crossing either
  b.other(0, 0.99, 0.5).other(1, 0.99, -0.5);
  check_vec(policy.apf_forces(b.data()).flock, 0.0, 0.0);
  check_vec(policy.apf_forces(b.data()).cross, 0.0, 0.0);
  // at 1.01: on, F_flock = 0.1 * 1 * (1, 0)
  b.other(0, 1.01, 0.5).other(1, 1.01, -0.5);
  check_vec(policy.apf_forces(b.data()).flock, 0.1, 0.0);
  // far away the pull does not grow: others at (3, 0), (3, 2) -> mean (3, 1), |.| = sqrt(10)
  // F_flock = 0.1 * (3, 1) / sqrt(10) = (0.0948683, 0.0316228)
  b.other(0, 3.0, 0.0).other(1, 3.0, 2.0);
  check_vec(policy.apf_forces(b.data()).flock, 0.3 / std::sqrt(10.0), 0.1 / std::sqrt(10.0));
  // total = nav (1, 0) + flock
  check_vec(policy.apf_force(b.data()), 1.0 + 0.3 / std::sqrt(10.0), 0.1 / std::sqrt(10.0));
}

TEST_CASE("apf: flock_centre = all includes the agent itself", "[apf]") {
  FlockingConfig all = polar_env();
  all.flock_centre = FlockCentre::kAll;
  const ApfPolicy others_policy = make_policy();
  const ApfPolicy all_policy = make_policy(ApfConfig(), all);
  ObsBuilder b;
  // others at (1.2, +-0.5): others' mean (1.2, 0) -> 1.2 > 1 -> (0.1, 0);
  // all: (2.4, 0) / 3 = (0.8, 0) -> 0.8 <= 1 -> off
  b.other(0, 1.2, 0.5).other(1, 1.2, -0.5);
  check_vec(others_policy.apf_forces(b.data()).flock, 0.1, 0.0);
  check_vec(all_policy.apf_forces(b.data()).flock, 0.0, 0.0);
  // others at (3, +-0.5): all -> (6, 0) / 3 = (2, 0) -> on, (0.1, 0)
  b.other(0, 3.0, 0.5).other(1, 3.0, -0.5);
  check_vec(all_policy.apf_forces(b.data()).flock, 0.1, 0.0);
}

TEST_CASE("apf: collision force per ray, weighted by the angle from the heading", "[apf]") {
  const ApfPolicy policy = make_policy();
  // v = 0: heading = direction to the target = east; rays 0..6 at -90..90 deg from east
  {
    ObsBuilder b;
    // ray 3 (straight ahead) at 0.5 units: delta 0, 5 * 1 * (1/0.5 - 1/1) / 0.5^2 = 20, to the west
    b.ray(3, 0.5);
    check_vec(policy.apf_forces(b.data()).col, -20.0, 0.0);
  }
  {
    ObsBuilder b;
    // ray 6 (+90 deg = north) at 0.5: delta = 0.2 * 90 / 30 = 0.6, 5 * 0.4 * 1 / 0.25 = 8, south
    b.ray(6, 0.5);
    check_vec(policy.apf_forces(b.data()).col, 0.0, -8.0);
  }
  {
    ObsBuilder b;
    // ray 0 (-90 deg = south) at 0.5: 8, to the north
    b.ray(0, 0.5);
    check_vec(policy.apf_forces(b.data()).col, 0.0, 8.0);
  }
  {
    ObsBuilder b;
    // ray 4 (+30 deg) at 0.5: delta 0.2, 5 * 0.8 * 4 = 16 against (cos 30, sin 30)
    b.ray(4, 0.5);
    check_vec(policy.apf_forces(b.data()).col, -16.0 * std::sqrt(3.0) / 2.0, -8.0);
  }
  {
    ObsBuilder b;
    // ray 1 (-60 deg) at 0.25: delta 0.4, 5 * 0.6 * (4 - 1) / 0.0625 = 144 against (0.5, -sqrt3/2)
    b.ray(1, 0.25);
    check_vec(policy.apf_forces(b.data()).col, -72.0, 72.0 * std::sqrt(3.0));
  }
  {
    ObsBuilder b;
    // at d_col (1 unit) and beyond: nothing
    b.ray(3, 1.0).ray(2, 1.5);
    check_vec(policy.apf_forces(b.data()).col, 0.0, 0.0);
  }
  {
    ObsBuilder b;
    // two rays add: ray 3 (-20, 0) + ray 6 (0, -8)
    b.ray(3, 0.5).ray(6, 0.5);
    check_vec(policy.apf_forces(b.data()).col, -20.0, -8.0);
  }
}

TEST_CASE("apf: heading follows the velocity, else the target", "[apf]") {
  const ApfPolicy policy = make_policy();
  ObsBuilder b;  // target east
  b.ray(3, 0.5);
  // moving north at 0.5 units/step: ray 3 points north -> (0, -20)
  b.velocity(0.0, 0.5);
  check_vec(policy.heading(b.data()), 0.0, 1.0);
  check_vec(policy.apf_forces(b.data()).col, 0.0, -20.0);
  // ray 6 is +90 deg from north = west: 8 to the east
  ObsBuilder c;
  c.velocity(0.0, 0.25).ray(6, 0.5);
  check_vec(policy.apf_forces(c.data()).col, 8.0, 0.0);
  // moving along (0.3, 0.4): heading (0.6, 0.8), ray 3 -> -20 * (0.6, 0.8)
  b.velocity(0.3, 0.4);
  check_vec(policy.apf_forces(b.data()).col, -12.0, -16.0);

  // v = 0, target north: heading north, ray 3 -> south
  ObsBuilder d;
  d.target(0.0, 10.0).ray(3, 0.5);
  check_vec(policy.heading(d.data()), 0.0, 1.0);
  check_vec(policy.apf_forces(d.data()).col, 0.0, -20.0);
  // below heading_min_speed_px: obs 1e-9 -> 1e-9 * 0.5 * 20 = 1e-8 px/step < 1e-6: still the target
  d.obs[13] = 1e-9;
  check_vec(policy.heading(d.data()), 0.0, 1.0);
  // obs 1e-6 -> 1e-5 px/step >= 1e-6: the velocity (east) wins
  d.obs[13] = 1e-6;
  check_vec(policy.heading(d.data()), 1.0, 0.0);
  check_vec(policy.apf_forces(d.data()).col, -20.0, 0.0);
  // on the target and at rest: +x by convention
  d.obs[13] = 0.0;
  d.target(0.0, 0.0);
  check_vec(policy.heading(d.data()), 1.0, 0.0);
}

TEST_CASE("apf: crossing force per other agent within d_cross", "[apf]") {
  const ApfPolicy policy = make_policy();
  ObsBuilder b;
  // other 0 at (0.5, 0): 5 * 2 * (1/0.5 - 1) / 0.25 = 40, pointing away (west); other 1 is far
  b.other(0, 0.5, 0.0);
  check_vec(policy.apf_forces(b.data()).cross, -40.0, 0.0);
  // others at (0, 0.5) and (-0.5, 0): (0, -40) + (40, 0)
  b.other(0, 0.0, 0.5).other(1, -0.5, 0.0);
  check_vec(policy.apf_forces(b.data()).cross, 40.0, -40.0);
  // at d_cross (1 unit): nothing
  b.other(0, 0.0, 1.0).other(1, 0.0, -1.0);
  check_vec(policy.apf_forces(b.data()).cross, 0.0, 0.0);
}

TEST_CASE("apf: the joint force is the sum of the four", "[apf]") {
  const ApfPolicy policy = make_policy();
  {
    // nav (1, 0) + ray 3 at 0.5 (-20, 0) = (-19, 0): exactly west -> u1 = -1, clipped u0 = 1
    ObsBuilder b;
    b.ray(3, 0.5);
    check_vec(policy.apf_force(b.data()), -19.0, 0.0);
    const Action a = act(policy, b);
    CHECK(a.u0 == 1.0);
    CHECK(a.u1 == -1.0);
  }
  {
    // nav (1, 0); ray 6 at 0.5: (0, -8); other 0 at (0.5, 0): cross (-40, 0);
    // others' mean ((0.5, 0) + (0, -10)) / 2 = (0.25, -5), |.| = sqrt(25.0625) > 1:
    // flock 0.1 * (0.25, -5) / sqrt(25.0625)
    ObsBuilder b;
    b.ray(6, 0.5).other(0, 0.5, 0.0);
    const double r = std::sqrt(25.0625);
    const double fx = 1.0 + 0.0 - 40.0 + 0.1 * 0.25 / r;
    const double fy = 0.0 - 8.0 + 0.0 - 0.1 * 5.0 / r;
    const ApfForces f = policy.apf_forces(b.data());
    check_vec(f.nav, 1.0, 0.0);
    check_vec(f.flock, 0.1 * 0.25 / r, -0.1 * 5.0 / r);
    check_vec(f.col, 0.0, -8.0);
    check_vec(f.cross, -40.0, 0.0);
    check_vec(policy.apf_force(b.data()), fx, fy);
    const Action a = act(policy, b);
    CHECK(a.u0 == 1.0);
    CHECK(a.u1 == Approx(std::atan2(fy, fx) / kPi));
  }
}

TEST_CASE("apf: zero distances give huge but finite forces", "[apf]") {
  const ApfPolicy policy = make_policy();
  {
    // ray 3 reads 0 (touching): d taken as 1e-3 -> 5 * (1000 - 1) / 1e-6 = 4.995e9, west
    ObsBuilder b;
    b.ray(3, 0.0);
    const Eigen::Vector2d col = policy.apf_forces(b.data()).col;
    REQUIRE(finite(col));
    CHECK(col.x() == Approx(-4.995e9));
    CHECK(col.y() == Approx(0.0).margin(1e-3));
    const Action a = act(policy, b);
    CHECK(a.u0 == 1.0);
    CHECK(a.u1 == -1.0);
  }
  {
    // every ray reads 0 (inside an obstacle): finite, and the +-k rays cancel sideways
    ObsBuilder b;
    for (int k = 0; k < 7; ++k) b.ray(k, 0.0);
    const Eigen::Vector2d f = policy.apf_force(b.data());
    REQUIRE(finite(f));
    CHECK(f.x() < 0.0);
    const Action a = act(policy, b);
    CHECK(std::isfinite(a.u0));
    CHECK(std::isfinite(a.u1));
  }
  {
    // another agent on the agent's own centre: no direction, no crossing force; tiny offsets are
    // capped at 1e-3: 5 * 2 * (1000 - 1) / 1e-6 = 9.99e9
    ObsBuilder b;
    b.other(0, 0.0, 0.0);
    check_vec(policy.apf_forces(b.data()).cross, 0.0, 0.0);
    b.other(0, 1e-5, 0.0);
    const Eigen::Vector2d cross = policy.apf_forces(b.data()).cross;
    REQUIRE(finite(cross));
    CHECK(cross.x() == Approx(-9.99e9));
    // on the target: nav is 0
    b.target(0.0, 0.0);
    check_vec(policy.apf_forces(b.data()).nav, 0.0, 0.0);
  }
}

TEST_CASE("apf: act runs act_one on every row", "[apf][policy]") {
  ApfPolicy policy = make_policy();
  CHECK(policy.name() == "apf");
  ObsBuilder a, b, c;
  b.ray(3, 0.5);
  c.target(0.0, 2.0).velocity(0.1, 0.0).other(0, 0.5, 0.0);
  AgentArray obs(3, 15);
  for (int k = 0; k < 15; ++k) {
    obs(0, k) = a.obs[k];
    obs(1, k) = b.obs[k];
    obs(2, k) = c.obs[k];
  }
  AgentArray actions;
  policy.act(obs, actions);
  REQUIRE(actions.rows() == 3);
  REQUIRE(actions.cols() == 2);
  const ObsBuilder* rows[3] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    const Action expected = act(policy, *rows[i]);
    CHECK(actions(i, 0) == expected.u0);
    CHECK(actions(i, 1) == expected.u1);
    CHECK(actions(i, 0) >= -1.0);
    CHECK(actions(i, 0) <= 1.0);
    CHECK(actions(i, 1) >= -1.0);
    CHECK(actions(i, 1) < 1.0);
  }

  // a clone acts identically
  auto copy = policy.clone();
  AgentArray copied;
  copy->act(obs, copied);
  CHECK((copied == actions).all());

  // wrong width is an input error
  AgentArray narrow(3, 14);
  narrow.setZero();
  CHECK_THROWS_AS(policy.act(narrow, actions), std::invalid_argument);
}

TEST_CASE("apf: the observation layout follows num_agents", "[apf][policy]") {
  FlockingConfig two = polar_env();
  two.num_agents = 2;
  REQUIRE(two.observation_dim() == 13);
  const ApfPolicy policy = make_policy(ApfConfig(), two);
  ObsBuilder b(two);
  // the single other at (1.5, 0): its mean is itself, 1.5 > 1 -> flock (0.1, 0); ray 3 at 0.5
  // (index 2 + 2 + 3 = 7) -> (-20, 0); nav (1, 0)
  b.other(0, 1.5, 0.0).ray(3, 0.5);
  REQUIRE(b.obs[7] == 0.125);
  const ApfForces f = policy.apf_forces(b.data());
  check_vec(f.flock, 0.1, 0.0);
  check_vec(f.col, -20.0, 0.0);
  check_vec(f.total(), -18.9, 0.0);
}

TEST_CASE("apf: the constructor validates both configs", "[apf][policy]") {
  ApfConfig bad_apf;
  bad_apf.beta_col = -1.0;
  try {
    ApfPolicy policy(bad_apf, FlockingConfig());
    FAIL("bad apf config accepted");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("apf.beta_col"));
  }

  // delta_k = 0.4 * 90 / 30 = 1.2 > 1 on the outer rays would attract towards obstacles
  ApfConfig big_delta;
  big_delta.collision_delta_per_30deg = 0.4;
  try {
    ApfPolicy policy(big_delta, FlockingConfig());
    FAIL("delta > 1 accepted");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("apf.collision_delta_per_30deg"));
  }

  FlockingConfig bad_env;
  bad_env.max_accel = 0.0;  // F_max = 0: the box mapping would divide by it
  CHECK_THROWS_AS(ApfPolicy(ApfConfig(), bad_env), std::invalid_argument);
}

TEST_CASE("apf: under env.neighbours the flock is the neighbours present; padding changes nothing",
          "[apf][neighbours]") {
  // two others: A 0.5 units away (inside d_cross), B far enough to pull the flock centre
  const ApfPolicy plain = make_policy();
  ObsBuilder b;
  b.other(0, 0.5, 0.3).other(1, 3.0, -2.0);
  FlockingConfig env = polar_env();
  env.neighbours = 4;  // the same two, nearest first, then two padding entries
  const ApfPolicy local = make_policy(ApfConfig(), env);
  std::vector<double> obs(env.observation_dim(), 0.0);
  obs[0] = b.obs[0];
  obs[1] = b.obs[1];
  obs[2] = b.obs[2];
  obs[3] = b.obs[3];
  obs[6] = 1.0;
  obs[7] = b.obs[4];
  obs[8] = b.obs[5];
  obs[11] = 1.0;
  // padding entries 2 and 3 (columns 12-21) stay zero
  for (int k = 0; k < env.num_rays; ++k) obs[22 + k] = 1.0;
  const ApfForces f = plain.apf_forces(b.data()), g = local.apf_forces(obs.data());
  REQUIRE(f.flock.norm() > 0.0);
  REQUIRE(f.cross.norm() > 0.0);
  // the same two agents in the same order: the same forces, to the bit
  CHECK(g.flock == f.flock);
  CHECK(g.cross == f.cross);
  CHECK(g.nav == f.nav);
  // a padding entry's values are never read
  obs[12] = 0.01;
  obs[13] = 0.01;
  CHECK(local.apf_forces(obs.data()).flock == f.flock);
  // flock_centre = all divides by the neighbours present plus self: 3, not 5
  ApfConfig all_cfg;
  FlockingConfig env_all = env;
  env_all.flock_centre = FlockCentre::kAll;
  FlockingConfig plain_all = polar_env();
  plain_all.flock_centre = FlockCentre::kAll;
  CHECK(make_policy(all_cfg, env_all).apf_forces(obs.data()).flock ==
        make_policy(all_cfg, plain_all).apf_forces(b.data()).flock);
}
