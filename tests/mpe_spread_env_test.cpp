// The MPE spread env: hand-computed physics, reward and observation from chosen states, the error
// paths, partial observability, the outcomes, and the equality test against MPE2's own traces
// (tests/data/mpe2_spread_trace_n3.json, _n5.json: scripts/mpe2_trace.py, tests/data/README.md).
// Default config unless a test says otherwise: dt 0.1, damping 0.25, mass 1, sensitivity 5,
// agent size 0.15 (collisions closer than 0.3), contact force 100, margin 1e-3.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/mpe_spread/mpe_spread_env.hpp"
#include "mpe_spread_test_support.hpp"

using spa::AgentArray;
using spa::MpeSpreadConfig;
using spa::MpeSpreadEnv;
using spa::MpeSpreadState;
using spa::SpreadOutcome;
using spa::test::spread_state;

namespace {

int code(SpreadOutcome o) { return static_cast<int>(o); }

// u = 0 everywhere is a = 1/2 on every component: no force
AgentArray no_force(int n) { return AgentArray::Zero(n, MpeSpreadConfig::kActionDim); }

// agents 0 and 1 overlap (0.2 apart, 0.1 of penetration), agent 2 is far; agent 0 moves right
MpeSpreadState collision_state() {
  return spread_state({{0.0, 0.0}, {0.2, 0.0}, {1.0, 1.0}}, {{0.1, 0.0}, {0.0, 0.0}, {0.0, 0.0}},
                    {{0.0, 0.5}, {0.2, 0.0}, {1.0, 0.8}});
}

// agent 0: a = (.5, 0, 1, 0, .5) -> force (5, 2.5); agent 1: none; agent 2: a3 = 1 -> (0, -5)
AgentArray collision_actions() {
  AgentArray u = no_force(3);
  u.row(0) << 0.0, -1.0, 1.0, -1.0, 0.0;
  u.row(2) << 0.0, 0.0, 0.0, 1.0, -1.0;
  return u;
}

}  // namespace

// --- physics --------------------------------------------------------------------------------

TEST_CASE("one step by hand: action force, contact force, damping, position first", "[mpe_spread][env]") {
  MpeSpreadEnv env;
  env.set_state(collision_state());
  const auto& r = env.step(collision_actions());
  const MpeSpreadState& s = env.state();
  // the contact: softplus(-(0.2 - 0.3) / 1e-3) * 1e-3 = 0.1 of penetration (to 1e-44), 100 * 0.1
  // = 10 along (p0 - p1) / |p0 - p1| = (-1, 0) on agent 0 and (+1, 0) on agent 1; the far pairs
  // are pushed by exp(-1114) and exp(-980): exactly 0 in double
  // agent 0: p += v dt = (0.01, 0); v = 0.75 (0.1, 0) + ((5, 2.5) + (-10, 0)) 0.1 = (-0.425, 0.25)
  CHECK(s.agent_pos(0, 0) == Approx(0.01).margin(1e-15));
  CHECK(s.agent_pos(0, 1) == 0.0);
  CHECK(s.agent_vel(0, 0) == Approx(-0.425).margin(1e-12));
  CHECK(s.agent_vel(0, 1) == Approx(0.25).margin(1e-15));
  // agent 1: at rest, pushed by +10: v = (1, 0), the position moves only next step
  CHECK(s.agent_pos(1, 0) == 0.2);
  CHECK(s.agent_vel(1, 0) == Approx(1.0).margin(1e-12));
  CHECK(s.agent_vel(1, 1) == 0.0);
  // agent 2: (0, -5) 0.1
  CHECK(s.agent_pos(2, 0) == 1.0);
  CHECK(s.agent_vel(2, 0) == 0.0);
  CHECK(s.agent_vel(2, 1) == Approx(-0.5).margin(1e-15));
  CHECK(r.t == 1);
  CHECK(r.outcome == code(SpreadOutcome::kRunning));
  CHECK(!r.terminated);
  CHECK(!r.truncated);
}

TEST_CASE("out-of-box actions are clipped to [-1, 1] before a = (u + 1) / 2", "[mpe_spread][env]") {
  MpeSpreadConfig c;
  c.num_agents = 1;
  MpeSpreadEnv env(c);
  env.set_state(spread_state({{0.0, 0.0}}, {{0.0, 0.0}}, {{1.0, 1.0}}));
  AgentArray u(1, 5);
  u << 7.0, -3.0, 4.0, 0.5, -9.0;  // a = (1, 0, 1, 0.75, 0): force 5 (1 - 0, 0 - 0.75) = (5, -3.75)
  env.step(u);
  CHECK(env.state().agent_vel(0, 0) == Approx(0.5).margin(1e-15));
  CHECK(env.state().agent_vel(0, 1) == Approx(-0.375).margin(1e-15));
  // the no_action component moves nothing
  MpeSpreadEnv still(c);
  still.set_state(spread_state({{0.0, 0.0}}, {{0.0, 0.0}}, {{1.0, 1.0}}));
  AgentArray noop = no_force(1);
  noop(0, 0) = 1.0;
  still.step(noop);
  CHECK((still.state().agent_vel == 0.0).all());
}

TEST_CASE("max_speed, when set, clips the speed after the velocity update", "[mpe_spread][env]") {
  MpeSpreadConfig c;
  c.num_agents = 1;
  c.max_speed = 0.3;
  MpeSpreadEnv env(c);
  env.set_state(spread_state({{0.0, 0.0}}, {{0.0, 0.0}}, {{1.0, 1.0}}));
  AgentArray u = no_force(1);
  u.row(0) << 0.0, -1.0, 1.0, -1.0, 1.0;  // force (5, 5): v = (0.5, 0.5), speed 0.707 > 0.3
  env.step(u);
  const double vx = env.state().agent_vel(0, 0), vy = env.state().agent_vel(0, 1);
  CHECK(std::sqrt(vx * vx + vy * vy) == Approx(0.3).margin(1e-15));
  CHECK(vx == Approx(vy).margin(1e-15));
}

// --- reward ---------------------------------------------------------------------------------

TEST_CASE("the reward: global (1 - local_ratio) + local local_ratio, collisions never count self",
          "[mpe_spread][reward]") {
  for (const double local_ratio : {0.5, 0.25, 0.0, 1.0}) {
    MpeSpreadConfig c;
    c.local_ratio = local_ratio;
    MpeSpreadEnv env(c);
    env.set_state(collision_state());
    const auto& r = env.step(collision_actions());
    // after the step: agents (0.01, 0), (0.2, 0), (1, 1); landmarks (0, 0.5), (0.2, 0), (1, 0.8):
    // nearest distances sqrt(0.01^2 + 0.5^2), 0 (agent 1), 0.2 (agent 2)
    const double global = -(std::sqrt(0.01 * 0.01 + 0.25) + 0.0 + 0.2);
    const double local[3] = {-1.0, -1.0, 0.0};  // 0 and 1 overlap (0.19 < 0.3); 2 touches none
    INFO("local_ratio " << local_ratio);
    for (int i = 0; i < 3; ++i) {
      CHECK(r.reward_terms(i, spa::kSpreadGlobal) == Approx(global).margin(1e-12));
      CHECK(r.reward_terms(i, spa::kSpreadLocal) == local[i]);
      CHECK(r.rewards[i] == Approx(global * (1.0 - local_ratio) + local[i] * local_ratio).margin(1e-12));
      CHECK(r.info(i, spa::kSpreadCollisions) == -0.5 * local[i]);
      CHECK(r.info(i, spa::kSpreadMinDistanceSum) == -r.reward_terms(i, spa::kSpreadGlobal));
    }
    // the episode's collisions: the info column summed over agents counts the pair once
    CHECK(r.info.col(spa::kSpreadCollisions).sum() == 1.0);
  }
}

TEST_CASE("collision_penalty = false (MPE2's curriculum stage 0) zeroes the local term only",
          "[mpe_spread][reward]") {
  MpeSpreadConfig c;
  c.collision_penalty = false;
  MpeSpreadEnv env(c);
  env.set_state(collision_state());
  const auto& r = env.step(collision_actions());
  CHECK((r.reward_terms.col(spa::kSpreadLocal) == 0.0).all());
  CHECK((r.rewards == 0.5 * r.reward_terms.col(spa::kSpreadGlobal)).all());
  CHECK(r.info(0, spa::kSpreadCollisions) == 0.5);  // still counted
}

TEST_CASE("the free functions: global reward, collisions, coverage", "[mpe_spread][reward]") {
  const MpeSpreadConfig c;
  MpeSpreadState s = spread_state({{0.0, 0.0}, {0.29, 0.0}, {0.0, 0.31}}, {{0, 0}, {0, 0}, {0, 0}},
                                {{0.0, 0.0}, {0.29, 0.05}, {0.0, 0.4}});
  CHECK(spa::spread_collisions(c, s, 0) == 1);  // 0.29 < 0.3, 0.31 is not
  CHECK(spa::spread_collisions(c, s, 1) == 1);
  CHECK(spa::spread_collisions(c, s, 2) == 0);
  CHECK(spa::spread_global_reward(s) == Approx(-(0.0 + 0.05 + 0.09)).margin(1e-15));
  CHECK(spa::spread_all_covered(c, s));       // 0, 0.05, 0.09 < 0.1
  s.landmark_pos(2, 1) = 0.45;                // 0.14 from agent 2, the nearest: uncovered
  CHECK(!spa::spread_all_covered(c, s));
}

// --- observation ----------------------------------------------------------------------------

TEST_CASE("observation layout: self_vel, self_pos, landmarks, others, comm zeros", "[mpe_spread][obs]") {
  MpeSpreadEnv env;
  const auto& spec = env.observation_spec();
  CHECK(spec.dim() == 18);
  CHECK(spec.slice("self_vel").offset == 0);
  CHECK(spec.slice("self_pos").offset == 2);
  CHECK(spec.slice("landmarks").offset == 4);
  CHECK(spec.slice("landmarks").size == 6);
  CHECK(spec.slice("others").offset == 10);
  CHECK(spec.slice("others").size == 4);
  CHECK(spec.slice("others").members == 0);
  CHECK(spec.slice("comm").offset == 14);
  CHECK(spec.slice("comm").size == 4);
  CHECK(spec.set_slice().members == 0);
  CHECK(std::isinf(spec.low[0]));
  CHECK(std::isinf(spec.high[17]));
  env.set_state(collision_state());
  const AgentArray& o = env.step(collision_actions()).observations;
  // agent 0 after the step: v (-0.425, 0.25), p (0.01, 0)
  const std::vector<double> expected0 = {-0.425, 0.25, 0.01, 0.0,
                                         0.0 - 0.01, 0.5, 0.2 - 0.01, 0.0, 1.0 - 0.01, 0.8,
                                         0.2 - 0.01, 0.0, 1.0 - 0.01, 1.0,
                                         0.0, 0.0, 0.0, 0.0};
  for (int k = 0; k < 18; ++k) CHECK(o(0, k) == Approx(expected0[k]).margin(1e-12));
  // agent 2 sees agents 0 then 1 (index order, itself left out)
  CHECK(o(2, 10) == Approx(0.01 - 1.0).margin(1e-15));
  CHECK(o(2, 11) == Approx(-1.0).margin(1e-15));
  CHECK(o(2, 12) == Approx(0.2 - 1.0).margin(1e-15));
  CHECK(o(2, 13) == Approx(-1.0).margin(1e-15));
  const auto& a = env.action_spec();
  CHECK(a.dim() == 5);
  CHECK(a.slice("move_right").offset == 2);
  CHECK(a.slice("move_up").offset == 4);
  CHECK(a.low == std::vector<double>(5, -1.0));
  CHECK(a.high == std::vector<double>(5, 1.0));
}

TEST_CASE("partial observability: the k nearest, nearest first, zero-padded", "[mpe_spread][obs]") {
  MpeSpreadConfig c;
  c.num_agents = 4;
  c.num_agent_neighbors = 2;
  c.num_landmark_neighbors = 5;  // more than the 4 landmarks: one zero record
  MpeSpreadEnv env(c);
  CHECK(env.observation_spec().dim() == 4 + 10 + 4 + 4);
  const MpeSpreadState s =
      spread_state({{0, 0}, {0.9, 0}, {0, -0.5}, {0.3, 0.3}}, {{0, 0}, {0, 0}, {0, 0}, {0, 0}},
                   {{1, 1}, {-0.2, 0}, {0, 0.6}, {2, 0}});
  const AgentArray& o = env.set_state(s);
  // agent 0's landmarks by distance: 1 (0.2), 2 (0.6), 0 (1.41), 3 (2), then padding
  const std::vector<double> landmarks = {-0.2, 0, 0, 0.6, 1, 1, 2, 0, 0, 0};
  for (int k = 0; k < 10; ++k) CHECK(o(0, 4 + k) == landmarks[k]);
  // its two nearest others: 3 (0.42), 2 (0.5); agent 1 (0.9) left out
  const std::vector<double> others = {0.3, 0.3, 0, -0.5};
  for (int k = 0; k < 4; ++k) CHECK(o(0, 14 + k) == others[k]);
  for (int k = 18; k < 22; ++k) CHECK(o(0, k) == 0.0);
  std::vector<int> ids;
  env.observed_neighbours(ids);
  CHECK(ids.empty());  // no set declared without others_as_set
}

TEST_CASE("others_as_set: presence flags, the declared set and who fills it", "[mpe_spread][obs]") {
  MpeSpreadConfig c;
  c.num_agents = 2;
  c.num_agent_neighbors = 3;  // one other agent, two padding records
  c.others_as_set = true;
  MpeSpreadEnv env(c);
  const auto& spec = env.observation_spec();
  const spa::Slice set = spec.set_slice();
  CHECK(set.name == "others");
  CHECK(set.members == 3);
  CHECK(set.member_size() == 3);
  CHECK(spec.low[set.offset + 2] == 0.0);
  CHECK(spec.high[set.offset + 2] == 1.0);
  const AgentArray& o =
      env.set_state(spread_state({{0, 0}, {0.5, -0.25}}, {{0, 0}, {0, 0}}, {{1, 1}, {2, 2}}));
  const std::vector<double> records = {0.5, -0.25, 1, 0, 0, 0, 0, 0, 0};
  for (int k = 0; k < 9; ++k) CHECK(o(0, set.offset + k) == records[k]);
  CHECK(o(1, set.offset) == -0.5);
  CHECK(o(1, set.offset + 2) == 1.0);
  std::vector<int> ids;
  env.observed_neighbours(ids);
  CHECK(ids == std::vector<int>{1, -1, -1, 0, -1, -1});
  env.step(no_force(2));
  env.observed_neighbours(ids);
  CHECK(ids == std::vector<int>{1, -1, -1, 0, -1, -1});
}

// --- episode --------------------------------------------------------------------------------

TEST_CASE("max_cycles truncates with covered or uncovered; then stepping is a logic_error",
          "[mpe_spread][episode]") {
  MpeSpreadConfig c;
  c.max_cycles = 3;
  MpeSpreadEnv env(c);
  // every landmark under an agent, nobody moving or overlapping: covered at the end
  env.set_state(
      spread_state({{0, 0}, {0.5, 0}, {1, 0}}, {{0, 0}, {0, 0}, {0, 0}}, {{0, 0.05}, {0.5, 0}, {1, 0}}));
  for (int t = 1; t <= 3; ++t) {
    const auto& r = env.step(no_force(3));
    CHECK(r.t == t);
    CHECK(r.truncated == (t == 3));
    CHECK(!r.terminated);  // covered early does not end the episode without terminate_on_success
    CHECK(r.outcome == code(t == 3 ? SpreadOutcome::kCovered : SpreadOutcome::kRunning));
  }
  CHECK_THROWS_AS(env.step(no_force(3)), std::logic_error);
  // one landmark out of reach: uncovered
  env.set_state(
      spread_state({{0, 0}, {0.5, 0}, {1, 0}}, {{0, 0}, {0, 0}, {0, 0}}, {{0, 0.15}, {0.5, 0}, {1, 0}}));
  for (int t = 1; t <= 3; ++t) env.step(no_force(3));
  CHECK(env.last_result().outcome == code(SpreadOutcome::kUncovered));
  CHECK(env.last_result().truncated);
  CHECK(env.max_episode_steps() == 3);
}

TEST_CASE("terminate_on_success ends the episode at the first covered step", "[mpe_spread][episode]") {
  MpeSpreadConfig c;
  c.num_agents = 1;
  c.terminate_on_success = true;
  MpeSpreadEnv env(c);
  // 0.25 from the landmark, coasting at 1 per time unit: at 0.1 after one step (0.15 away), then
  // at 0.1 + 0.75 * 0.1 = 0.175 (0.075 away, covered) after the second
  env.set_state(spread_state({{0, 0}}, {{1, 0}}, {{0.25, 0}}));
  const AgentArray hold = no_force(1);
  CHECK(env.step(hold).outcome == code(SpreadOutcome::kRunning));
  const auto& r = env.step(hold);
  CHECK(env.state().agent_pos(0, 0) == Approx(0.175).margin(1e-15));
  CHECK(r.t == 2);
  CHECK(r.terminated);
  CHECK(!r.truncated);
  CHECK(r.outcome == code(SpreadOutcome::kCovered));
  CHECK_THROWS_AS(env.step(hold), std::logic_error);
}

TEST_CASE("bad actions throw invalid_argument and leave the state unchanged", "[mpe_spread][env]") {
  MpeSpreadEnv env;
  CHECK_THROWS_AS(env.step(no_force(3)), std::logic_error);  // before reset
  env.reset(3);
  const MpeSpreadState before = env.state();
  AgentArray wrong = AgentArray::Zero(3, 4);
  CHECK_THROWS_WITH(env.step(wrong), "invalid actions of shape [3, 4]: expected [3, 5]");
  CHECK_THROWS_WITH(env.step(no_force(2)), "invalid actions of shape [2, 5]: expected [3, 5]");
  AgentArray nan = no_force(3);
  nan(1, 3) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(env.step(nan), Catch::StartsWith("invalid action of agent 1 = (0, 0, 0, nan, 0)"));
  AgentArray inf = no_force(3);
  inf(2, 0) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(env.step(inf), std::invalid_argument);
  CHECK((env.state().agent_pos == before.agent_pos).all());
  CHECK(env.state().t == 0);
}

TEST_CASE("set_state refuses states of the wrong shape, non-finite or out of the episode",
          "[mpe_spread][env]") {
  MpeSpreadEnv env;
  MpeSpreadState s = collision_state();
  s.agent_vel.resize(2, 2);
  CHECK_THROWS_WITH(env.set_state(s), "invalid state.agent_vel = 2 rows: expected 3 (env.num_agents)");
  s = collision_state();
  s.landmark_pos.resize(4, 2);
  CHECK_THROWS_WITH(env.set_state(s), "invalid state.landmark_pos = 4 rows: expected 3 (env.num_landmarks)");
  s = collision_state();
  s.agent_pos(0, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(env.set_state(s),
                    "invalid state.agent_pos = a non-finite value: expected finite numbers");
  s = collision_state();
  s.t = 26;
  CHECK_THROWS_WITH(env.set_state(s), "invalid state.t = 26: expected in [0, 25] (env.max_cycles)");
  s.t = 25;
  CHECK_THROWS_WITH(env.set_state(s), Catch::StartsWith("invalid state.outcome = running"));
  s.outcome = SpreadOutcome::kUncovered;
  env.set_state(s);
  CHECK(env.last_result().truncated);
  CHECK_THROWS_AS(env.step(no_force(3)), std::logic_error);
}

TEST_CASE("reset draws agents then landmarks uniform in [-1, 1)^2 from the seed alone",
          "[mpe_spread][reset]") {
  MpeSpreadConfig c;
  c.num_agents = 4;
  c.num_landmarks = 6;
  MpeSpreadEnv env(c);
  const AgentArray first = env.reset(42);
  const MpeSpreadState s = env.state();
  CHECK(s.agent_pos.rows() == 4);
  CHECK(s.landmark_pos.rows() == 6);
  CHECK((s.agent_vel == 0.0).all());
  CHECK(s.t == 0);
  // the draw order: Rng(seed).uniform(-1, 1) for agent 0's x, y, agent 1's, ..., then landmarks
  spa::Rng rng(42);
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 2; ++d) CHECK(s.agent_pos(i, d) == rng.uniform(-1.0, 1.0));
  for (int l = 0; l < 6; ++l)
    for (int d = 0; d < 2; ++d) CHECK(s.landmark_pos(l, d) == rng.uniform(-1.0, 1.0));
  env.step(no_force(4));
  CHECK((env.reset(42) == first).all());
  CHECK(!(env.reset(43) == first).all());
  // the range over many seeds, and its mean near 0
  double sum = 0.0, lo = 1.0, hi = -1.0;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    env.reset(seed);
    sum += env.state().agent_pos.sum() + env.state().landmark_pos.sum();
    lo = std::min({lo, env.state().agent_pos.minCoeff(), env.state().landmark_pos.minCoeff()});
    hi = std::max({hi, env.state().agent_pos.maxCoeff(), env.state().landmark_pos.maxCoeff()});
  }
  CHECK(lo >= -1.0);
  CHECK(hi < 1.0);
  CHECK(lo < -0.99);
  CHECK(hi > 0.99);
  CHECK(std::abs(sum / (500 * 20)) < 0.03);
}

namespace {

// mixes the bits of every value into h (spa::mix64, the mix that seeds spa::Rng)
void mix_values(std::uint64_t& h, const AgentArray& values) {
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, values.data() + k, sizeof bits);
    h = spa::mix64(h ^ bits);
  }
}

// episodes from seeds 7, 8, ... under actions u ~ U[-1.2, 1.2)^5 from Rng(99) (clipping
// exercised) for `steps` steps: the hash of every observation, reward and reward term, and how
// many episodes were begun. Checks on the way that the env hands out the same buffers each step
struct Played {
  std::uint64_t hash = 0;
  int episodes = 0;
};
Played play(spa::MultiAgentEnv& env, int steps) {
  spa::Rng rng(99);
  std::uint64_t seed = 7;
  Played out;
  mix_values(out.hash, env.reset(seed));
  out.episodes = 1;
  AgentArray a(env.num_agents(), MpeSpreadConfig::kActionDim);
  const double* buffer = nullptr;
  for (int step = 0; step < steps; ++step) {
    for (Eigen::Index k = 0; k < a.size(); ++k) a.data()[k] = rng.uniform(-1.2, 1.2);
    const auto& r = env.step(a);
    if (buffer) CHECK(r.observations.data() == buffer);
    buffer = r.observations.data();
    mix_values(out.hash, r.observations);
    mix_values(out.hash, r.rewards.transpose());
    mix_values(out.hash, r.reward_terms);
    if (r.truncated) {
      mix_values(out.hash, env.reset(++seed));
      ++out.episodes;
    }
  }
  return out;
}

}  // namespace

TEST_CASE("determinism: a fixed seed and action sequence give a fixed hash, clones the same",
          "[mpe_spread][determinism]") {
  // 1000 steps, 40 whole episodes. The constant was printed by this test once (its INFO line;
  // x86-64, glibc 2.36 libm, g++ 12.2 -O3); a change means the simulation changed, or the
  // platform's libm rounds exp/log1p/sqrt otherwise
  MpeSpreadEnv env;
  const Played p = play(env, 1000);
  INFO("hash 0x" << std::hex << p.hash << std::dec << " over " << p.episodes << " episodes");
  CHECK(p.episodes == 41);
  CHECK(p.hash == 0x0215e87963ffc3b3ULL);
  // a clone of an env in mid-episode replays the same from its own reset, and leaves the original
  auto copy = env.clone();
  CHECK(copy->num_agents() == 3);
  CHECK(copy->max_episode_steps() == 25);
  CHECK(&copy->episode_spec() == &spa::mpe_spread_episode_spec());
  const MpeSpreadState before = env.state();
  CHECK(play(*copy, 1000).hash == p.hash);
  CHECK((env.state().agent_pos == before.agent_pos).all());
}

// --- the equality test against MPE2 ---------------------------------------------------------

namespace {

struct TraceCheck {
  int episodes = 0, steps = 0;
  double max_obs_diff = 0.0, max_reward_diff = 0.0;
};

// Replays every episode of an MPE2 trace (scripts/mpe2_trace.py) through MpeSpreadEnv: the
// initial state injected, each step's actions a in [0, 1] fed as u = 2a - 1, every observation
// and reward compared to 1e-9.
TraceCheck replay_trace(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  const nlohmann::json trace = nlohmann::json::parse(in);
  TraceCheck out;
  for (const auto& run : trace.at("runs")) {
    MpeSpreadConfig c;
    c.num_agents = trace.at("num_agents").get<int>();
    c.local_ratio = trace.at("local_ratio").get<double>();
    c.max_cycles = trace.at("max_cycles").get<int>();
    c.num_agent_neighbors = run.at("num_agent_neighbors").get<int>();
    c.num_landmark_neighbors = run.at("num_landmark_neighbors").get<int>();
    MpeSpreadEnv env(c);
    const int n = c.num_agents;
    for (const auto& ep : run.at("episodes")) {
      MpeSpreadState s = spread_state(ep.at("agent_pos").get<std::vector<std::vector<double>>>(),
                                    ep.at("agent_vel").get<std::vector<std::vector<double>>>(),
                                    ep.at("landmark_pos").get<std::vector<std::vector<double>>>());
      s.seed = ep.at("seed").get<std::uint64_t>();
      auto compare_obs = [&](const AgentArray& got, const nlohmann::json& want, int t) {
        REQUIRE(static_cast<int>(want.size()) == n);
        for (int i = 0; i < n; ++i) {
          const auto row = want[static_cast<std::size_t>(i)].get<std::vector<double>>();
          REQUIRE(static_cast<int>(row.size()) == got.cols());
          for (std::size_t k = 0; k < row.size(); ++k) {
            const double d = std::abs(got(i, static_cast<Eigen::Index>(k)) - row[k]);
            out.max_obs_diff = std::max(out.max_obs_diff, d);
            if (d > 1e-9)
              FAIL_CHECK(run.at("label").get<std::string>()
                         << " seed " << s.seed << " t " << t << " agent " << i << " obs[" << k
                         << "] = " << got(i, static_cast<Eigen::Index>(k)) << ", MPE2 " << row[k]);
          }
        }
      };
      compare_obs(env.set_state(s), ep.at("initial_observations"), 0);
      int t = 0;
      for (const auto& step : ep.at("steps")) {
        ++t;
        const auto a = step.at("actions").get<std::vector<std::vector<double>>>();
        AgentArray u(n, MpeSpreadConfig::kActionDim);
        for (int i = 0; i < n; ++i)
          for (int k = 0; k < MpeSpreadConfig::kActionDim; ++k)
            u(i, k) = 2.0 * a[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] - 1.0;
        const auto& r = env.step(u);
        compare_obs(r.observations, step.at("observations"), t);
        const auto rewards = step.at("rewards").get<std::vector<double>>();
        for (int i = 0; i < n; ++i) {
          const double d = std::abs(r.rewards[i] - rewards[static_cast<std::size_t>(i)]);
          out.max_reward_diff = std::max(out.max_reward_diff, d);
          if (d > 1e-9)
            FAIL_CHECK("seed " << s.seed << " t " << t << " agent " << i << " reward " << r.rewards[i]
                               << ", MPE2 " << rewards[static_cast<std::size_t>(i)]);
        }
        CHECK(r.truncated == step.at("truncated").get<bool>());
        CHECK(r.terminated == step.at("terminated").get<bool>());
        ++out.steps;
      }
      CHECK(t == c.max_cycles);
      ++out.episodes;
    }
  }
  return out;
}

void check_trace(const std::string& path) {
  const TraceCheck r = replay_trace(path);
  WARN(path << ": " << r.episodes << " episodes, " << r.steps << " steps; max |obs - MPE2| = "
            << r.max_obs_diff << ", max |reward - MPE2| = " << r.max_reward_diff);
  CHECK(r.episodes >= 4);
  CHECK(r.max_obs_diff <= 1e-9);
  CHECK(r.max_reward_diff <= 1e-9);
}

}  // namespace

TEST_CASE("MPE2's simple_spread_v3 traces replay to 1e-9: N = 3 and N = 5", "[mpe_spread][mpe2_trace]") {
  // the committed traces, and a fresh one where tests/mpe2_trace_test.sh recorded it from MPE2's
  // sources (SPA_MPE2_TRACE_DIR)
  std::vector<std::string> dirs = {SPA_TEST_DATA_DIR};
  if (const char* fresh = std::getenv("SPA_MPE2_TRACE_DIR")) dirs.emplace_back(fresh);
  for (const auto& dir : dirs)
    for (const char* name : {"mpe2_spread_trace_n3.json", "mpe2_spread_trace_n5.json"})
      check_trace(dir + "/" + name);
}
