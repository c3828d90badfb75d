// The simple_spread priors: the assignment solver against enumeration, the force-to-action map
// through the env, the PD law reaching and stopping on a landmark, each prior's choice of
// landmark, and their coverage over many seeds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

#include "spa/core/evaluator.hpp"
#include "spa/core/rng.hpp"
#include "spa/mpe_spread/mpe_spread_env.hpp"
#include "spa/spread/spread_policies.hpp"
#include "mpe_spread_test_support.hpp"

using spa::AgentArray;
using spa::AssignmentPolicy;
using spa::MpeSpreadConfig;
using spa::MpeSpreadEnv;
using spa::MpeSpreadState;
using spa::NearestLandmarkPolicy;
using spa::test::message_of;
using spa::test::spread_state;

namespace {

// the least summed cost over every one-to-one assignment (rows <= cols), by enumeration
double brute_force_cost(const std::vector<double>& cost, int rows, int cols) {
  std::vector<int> perm(static_cast<std::size_t>(cols));
  std::iota(perm.begin(), perm.end(), 0);
  double best = 1e300;
  do {
    double sum = 0.0;
    for (int r = 0; r < rows; ++r)
      sum += cost[static_cast<std::size_t>(r) * cols + perm[static_cast<std::size_t>(r)]];
    best = std::min(best, sum);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

}  // namespace

TEST_CASE("min_cost_assignment finds the least summed cost, any shape", "[spread_policies]") {
  spa::Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = 1 + static_cast<int>(rng.below(6)), cols = 1 + static_cast<int>(rng.below(6));
    std::vector<double> cost(static_cast<std::size_t>(rows * cols));
    for (double& c : cost) c = rng.uniform(0.0, 3.0);
    const std::vector<int> match = spa::min_cost_assignment(cost, rows, cols);
    REQUIRE(static_cast<int>(match.size()) == rows);
    // one to one, min(rows, cols) pairs
    std::vector<int> taken(static_cast<std::size_t>(cols), 0);
    int pairs = 0;
    double sum = 0.0;
    for (int r = 0; r < rows; ++r) {
      if (match[static_cast<std::size_t>(r)] < 0) continue;
      ++pairs;
      ++taken[static_cast<std::size_t>(match[static_cast<std::size_t>(r)])];
      sum += cost[static_cast<std::size_t>(r) * cols + match[static_cast<std::size_t>(r)]];
    }
    CHECK(pairs == std::min(rows, cols));
    CHECK(*std::max_element(taken.begin(), taken.end()) <= 1);
    // the optimum, by enumeration of the smaller side's choices
    std::vector<double> t(cost.size());
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        t[static_cast<std::size_t>(c) * rows + r] = cost[static_cast<std::size_t>(r) * cols + c];
    const double best = rows <= cols ? brute_force_cost(cost, rows, cols) : brute_force_cost(t, cols, rows);
    CHECK(sum == Approx(best).margin(1e-12));
  }
  CHECK(spa::min_cost_assignment({}, 2, 0) == std::vector<int>{-1, -1});
}

TEST_CASE("spread_force_to_action gives the force back through the env's a = (u + 1) / 2",
          "[spread_policies]") {
  MpeSpreadConfig c;
  c.num_agents = 1;
  for (const auto& f : std::vector<std::vector<double>>{{2.0, -3.5}, {5.0, 5.0}, {-0.25, 0.0}, {9.0, -9.0}}) {
    MpeSpreadEnv env(c);
    env.set_state(spread_state({{0.0, 0.0}}, {}, {{1.0, 1.0}}));
    AgentArray u(1, 5);
    spa::spread_force_to_action(f[0], f[1], c.sensitivity, &u(0, 0));
    CHECK(u(0, 0) == 0.0);
    CHECK(((u >= -1.0) && (u <= 1.0)).all());
    env.step(u);
    // v = force / mass dt from rest, the force clipped per component to +-sensitivity
    CHECK(env.state().agent_vel(0, 0) == Approx(std::clamp(f[0], -5.0, 5.0) * 0.1).margin(1e-15));
    CHECK(env.state().agent_vel(0, 1) == Approx(std::clamp(f[1], -5.0, 5.0) * 0.1).margin(1e-15));
  }
}

TEST_CASE("the PD law reaches a landmark and stops on it", "[spread_policies]") {
  MpeSpreadConfig c;
  c.num_agents = 1;
  c.max_cycles = 25;
  for (const double pole : {0.0, 0.3, 0.6}) {
    for (const auto& target : std::vector<std::vector<double>>{{1.5, -1.0}, {-0.3, 0.2}, {2.0, 2.0}}) {
      MpeSpreadEnv env(c);
      NearestLandmarkPolicy policy(c, spa::SpreadControllerConfig{pole});
      const AgentArray* obs = &env.set_state(spread_state({{0.0, 0.0}}, {}, {target}));
      AgentArray a;
      for (int t = 0; t < 25; ++t) {
        policy.act(*obs, a);
        obs = &env.step(a).observations;
      }
      INFO("pole " << pole << ", target (" << target[0] << ", " << target[1] << ")");
      const double dx = env.state().agent_pos(0, 0) - target[0], dy = env.state().agent_pos(0, 1) - target[1];
      CHECK(std::hypot(dx, dy) < 0.01);
      CHECK(env.state().agent_vel.matrix().norm() < 0.05);
      CHECK(env.last_result().outcome == static_cast<int>(spa::SpreadOutcome::kCovered));
    }
  }
}

TEST_CASE("nearest landmark leaves a conflict unresolved, the assignment resolves it", "[spread_policies]") {
  // both agents are closest to landmark 0; the matching sends agent 1 to landmark 1 (0.4 + 0.9
  // in total against 0.5 + 1.3 the other way round)
  MpeSpreadConfig c;
  c.num_agents = 2;
  MpeSpreadEnv env(c);
  const AgentArray& obs = env.set_state(spread_state({{0.0, 0.0}, {0.5, 0.0}}, {}, {{0.4, 0.0}, {1.4, 0.0}}));
  NearestLandmarkPolicy nearest(c);
  AssignmentPolicy assignment(c);
  AgentArray a_near, a_assign;
  nearest.act(obs, a_near);
  assignment.act(obs, a_assign);
  // agent 0 heads right (+x) under both; agent 1 turns back left under nearest, right under assignment
  CHECK(a_near(0, 2) > 0.0);
  CHECK(a_assign(0, 2) > 0.0);
  CHECK(a_near(1, 2) < 0.0);
  CHECK(a_assign(1, 2) > 0.0);
  CHECK(nearest.name() == "nearest-landmark");
  CHECK(assignment.name() == "assignment");
  CHECK(assignment.clone()->name() == "assignment");
}

TEST_CASE("more agents than landmarks: the unassigned agent brakes", "[spread_policies]") {
  MpeSpreadConfig c;
  c.num_agents = 3;
  c.num_landmarks = 1;
  MpeSpreadEnv env(c);
  MpeSpreadState s = spread_state({{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}, {}, {{0.1, 0.0}});
  s.agent_vel.row(1) << 0.5, 0.0;
  const AgentArray& obs = env.set_state(s);
  AgentArray a;
  AssignmentPolicy(c).act(obs, a);
  CHECK(a(0, 2) > 0.0);   // agent 0 takes the landmark
  CHECK(a(1, 2) < 0.0);   // agent 1 brakes against its velocity
  CHECK(a.row(2).abs().maxCoeff() == 0.0);  // agent 2, at rest, asks for nothing
}

TEST_CASE("partial observability: the priors read the padded records correctly", "[spread_policies]") {
  MpeSpreadConfig c;
  c.num_agents = 3;
  c.num_agent_neighbors = 4;     // 2 others and 2 padding records
  c.num_landmark_neighbors = 5;  // 3 landmarks and 2 padding records
  c.others_as_set = true;
  MpeSpreadEnv env(c);
  // a padding landmark record reads (0, 0), the agent's own position: it must not be chosen
  const AgentArray& obs = env.set_state(
      spread_state({{0.0, 0.0}, {0.8, 0.8}, {-0.8, 0.8}}, {}, {{0.5, 0.0}, {0.8, 0.6}, {-0.8, 0.6}}));
  AgentArray a;
  NearestLandmarkPolicy(c).act(obs, a);
  CHECK(a(0, 2) > 0.0);
  AssignmentPolicy(c).act(obs, a);
  CHECK(a(0, 2) > 0.0);
  CHECK(a(1, 3) > 0.0);  // agent 1 goes down to landmark 1
  CHECK(a(2, 3) > 0.0);
}

TEST_CASE("coverage over seeds: the assignment covers far more often than the nearest landmark",
          "[spread_policies]") {
  const MpeSpreadConfig c;
  MpeSpreadEnv env(c);
  spa::EvalConfig eval;
  eval.episodes = 200;
  eval.seed_base = 0;
  eval.threads = 1;
  const spa::EvalResult near = spa::evaluate(env, NearestLandmarkPolicy(c), eval);
  const spa::EvalResult assign = spa::evaluate(env, AssignmentPolicy(c), eval);
  const double near_rate = near.metrics.at("coverage_rate").mean,
               assign_rate = assign.metrics.at("coverage_rate").mean;
  INFO("coverage: nearest " << near_rate << ", assignment " << assign_rate);
  CHECK(assign_rate > 0.8);
  CHECK(near_rate < assign_rate - 0.2);
  CHECK(assign.metrics.at("return").mean > near.metrics.at("return").mean);  // the return
}

TEST_CASE("the controller config validates and round-trips", "[spread_policies][config]") {
  spa::SpreadControllerConfig c;
  CHECK_NOTHROW(c.validate());
  c.pole = 1.0;
  CHECK_THAT(message_of([&] { c.validate(); }),
             Catch::StartsWith("invalid spread.pole = 1: expected a number in [0, 1)"));
  c.pole = 0.5;
  CHECK(spa::Json(c).get<spa::SpreadControllerConfig>().pole == 0.5);
  CHECK_THAT(message_of([&] { spa::Json{{"gain", 2}}.get<spa::SpreadControllerConfig>(); }),
             Catch::Contains("spread.gain"));
  CHECK_THAT(message_of(
                 [] { NearestLandmarkPolicy(MpeSpreadConfig{}, spa::SpreadControllerConfig{-0.5}); }),
             Catch::StartsWith("invalid spread.pole = -0.5"));
}
