#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "spa/flocking/flocking_env.hpp"
#include "spa/flocking/flocking_layout.hpp"

using spa::ActionMode;
using spa::FlockingConfig;
using spa::FlockingLayout;

namespace {

void check_slice(const spa::BoxSpec& box, const char* name, int offset, int size) {
  INFO("slice " << name);
  const spa::Slice& s = box.slice(name);
  CHECK(s.offset == offset);
  CHECK(s.size == size);
}

}  // namespace

TEST_CASE("layout: the observation's fields by name, as the env declares them", "[layout]") {
  FlockingConfig c;  // 3 agents, 7 rays: target 0-1, others 2-5, rays 6-12, velocity 13-14
  spa::FlockingEnv env(c);
  const auto& obs = env.observation_spec();
  check_slice(obs, "target", 0, 2);
  check_slice(obs, "others", 2, 4);
  check_slice(obs, "rays", 6, 7);
  check_slice(obs, "velocity", 13, 2);
  CHECK(obs.dim() == 15);
  CHECK_THROWS_WITH(obs.slice("speed"),
                    Catch::Contains("no slice 'speed'") && Catch::Contains("target, others, rays, velocity"));

  c.num_agents = 5;
  c.num_rays = 3;
  const FlockingLayout five(c);
  CHECK(five.rays() == 10);
  CHECK(five.velocity() == 13);
  CHECK(five.observation_dim() == 15);
  CHECK(five.observation_dim() == c.observation_dim());
  c.num_agents = 1;
  CHECK(FlockingLayout(c).observation_slices()[1].size == 0);  // no others
}

TEST_CASE("layout: the action's fields under each env.action_mode", "[layout]") {
  FlockingConfig c;
  c.action_mode = ActionMode::kCartesian;
  check_slice(spa::FlockingEnv(c).action_spec(), "force", 0, 2);
  c.action_mode = ActionMode::kPolar;
  check_slice(spa::FlockingEnv(c).action_spec(), "thrust", 0, 1);
  check_slice(spa::FlockingEnv(c).action_spec(), "angle", 1, 1);
  c.action_mode = ActionMode::kPolarAbs;
  check_slice(spa::FlockingEnv(c).action_spec(), "angle", 1, 1);
  c.action_mode = ActionMode::kPolarVector;
  check_slice(spa::FlockingEnv(c).action_spec(), "thrust", 0, 1);
  check_slice(spa::FlockingEnv(c).action_spec(), "direction", 1, 2);
  CHECK(spa::FlockingEnv(c).action_spec().dim() == 3);
}

TEST_CASE("layout: force -> action -> force gives the force back in every mapping", "[layout]") {
  // F_max = 0.5: a force of magnitude 0.3 towards (-0.6, 0.8) and one beyond F_max eastwards
  for (ActionMode mode : {ActionMode::kPolar, ActionMode::kCartesian, ActionMode::kPolarAbs,
                          ActionMode::kPolarVector}) {
    FlockingConfig c;
    c.action_mode = mode;
    const FlockingLayout layout(c);
    INFO("mode " << static_cast<int>(mode));
    double u[3] = {9, 9, 9};
    layout.force_to_action({-0.6, 0.8}, 0.3, u);
    double fx = 0, fy = 0, f = 0;
    spa::action_to_force(mode, u, layout.max_force(), fx, fy, f);
    CHECK(f == Approx(0.3));
    CHECK(fx == Approx(-0.18));
    CHECK(fy == Approx(0.24));
    layout.force_to_action({5.0, 0.0}, u);  // clipped to F_max
    spa::action_to_force(mode, u, layout.max_force(), fx, fy, f);
    CHECK(f == Approx(0.5));
    CHECK(fx == Approx(0.5));
    CHECK(fy == Approx(0.0).margin(1e-12));
    layout.force_to_action({0.0, 0.0}, 0.4, u);  // no direction: no force, whatever magnitude
    spa::action_to_force(mode, u, layout.max_force(), fx, fy, f);
    CHECK(f == 0.0);
  }
}

TEST_CASE("layout: the heading an observation implies (SPEC 3)", "[layout]") {
  FlockingConfig c;  // v_max 0.5 units = 10 px/step
  const FlockingLayout layout(c);
  double obs[15] = {};
  obs[0] = 0.3;  // target east
  obs[1] = -0.4;
  obs[13] = 0.0;  // standing: the heading points at the target
  obs[14] = 0.0;
  Eigen::Vector2d h = layout.heading(obs);
  CHECK(h.x() == Approx(0.6));
  CHECK(h.y() == Approx(-0.8));
  obs[13] = -0.5;  // moving west at 5 px/step: the velocity's direction
  h = layout.heading(obs);
  CHECK(h.x() == Approx(-1.0));
  CHECK(h.y() == Approx(0.0).margin(1e-12));
  obs[0] = obs[1] = obs[13] = 0.0;  // on the target, standing: +x
  h = layout.heading(obs);
  CHECK((h.x() == 1.0 && h.y() == 0.0));
}

TEST_CASE("layout: env.neighbours' entries, their stride and the padding", "[layout][neighbours]") {
  FlockingConfig c;
  c.neighbours = 3;
  const FlockingLayout layout(c);
  CHECK(layout.num_others() == 3);
  CHECK(layout.other_stride() == 5);
  CHECK(layout.rays() == 2 + 15);
  CHECK(layout.observation_dim() == c.observation_dim());
  std::vector<double> obs(layout.observation_dim(), 0.0);
  obs[2 + 5 + 4] = 1.0;  // entry 1 present, entries 0 and 2 padding
  obs[2 + 5] = 0.25;
  CHECK_FALSE(layout.other_present(obs.data(), 0));
  CHECK(layout.other_present(obs.data(), 1));
  CHECK(layout.other(obs.data(), 1)[0] == 0.25);
  const FlockingLayout plain{FlockingConfig{}};
  CHECK(plain.other_stride() == 2);
  CHECK(plain.other_present(obs.data(), 1));
}
