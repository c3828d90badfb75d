// Episode recording, its JSON, and the Fig. 4 style SVG.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <string>

#include "spa/flocking/episode_render.hpp"

using spa::AgentArray;
using spa::EpisodeTrace;

namespace {

// full thrust straight at the target: reads only the first two observation entries
class TowardTarget final : public spa::Policy {
 public:
  std::string name() const override { return "toward-target"; }
  // full thrust at the target in the default action mode, polar_vector: (|F|, direction)
  void act(const AgentArray& obs, AgentArray& actions) override {
    actions.resize(obs.rows(), 3);
    for (Eigen::Index i = 0; i < obs.rows(); ++i) actions.row(i) << 1.0, obs(i, 0), obs(i, 1);
  }
  std::unique_ptr<spa::Policy> clone() const override {
    return std::make_unique<TowardTarget>(*this);
  }
};

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

// a 100 px map with one disc, one square and two agents that take two steps each
EpisodeTrace hand_trace() {
  EpisodeTrace t;
  t.seed = 9;
  t.policy = "hand";
  t.map_size_px = 100;
  t.unit_px = 20;
  t.agent_radius_px = 4;
  t.target_size_px = 3;
  t.target = {90, 50};
  t.start_positions.resize(2, 2);
  t.start_positions << 10, 10,  10, 30;
  t.disc_centres.resize(1, 2);
  t.disc_centres << 50, 80;
  t.disc_radii.setConstant(1, 10);
  t.square_centres.resize(1, 2);
  t.square_centres << 50, 20;
  t.square_half_sides.setConstant(1, 5);
  for (int k = 1; k <= 2; ++k) {
    spa::TraceStep s;
    s.positions.resize(2, 2);
    s.positions << 10 + 10 * k, 10,  10 + 10 * k, 30;
    s.velocities = AgentArray::Zero(2, 2);
    s.actions = AgentArray::Zero(2, 2);
    s.reward_terms = AgentArray::Zero(2, spa::kNumRewardTerms);
    s.rewards = Eigen::ArrayXd::Zero(2);
    s.outcome = k == 2 ? spa::Outcome::kCollision : spa::Outcome::kRunning;
    t.steps.push_back(s);
  }
  t.outcome = spa::Outcome::kCollision;
  return t;
}

}  // namespace

TEST_CASE("record_episode plays to the end and keeps the scenario", "[render]") {
  spa::FlockingEnv env;
  TowardTarget policy;
  const EpisodeTrace trace = spa::record_episode(env, policy, 3);
  const spa::FlockingState start = spa::reset_state(env.model(), 3);
  CHECK(trace.seed == 3);
  CHECK(trace.policy == "toward-target");
  CHECK(trace.map_size_px == 720);
  CHECK(trace.target == start.target);
  CHECK((trace.start_positions.array() == start.positions.array()).all());
  CHECK((trace.disc_radii == start.disc_radii).all());
  REQUIRE(trace.length() >= 1);
  CHECK(trace.length() <= 100);
  CHECK(trace.outcome != spa::Outcome::kRunning);
  CHECK(trace.outcome == trace.steps.back().outcome);
  for (int t = 0; t + 1 < trace.length(); ++t) CHECK(trace.steps[t].outcome == spa::Outcome::kRunning);
  // the last recorded positions are the env's final state
  CHECK((trace.steps.back().positions.array() == env.state().positions.array()).all());
  CHECK(trace.steps[0].actions(0, 0) == 1.0);
  // each step keeps the observations its actions came from: the first, those of reset(3)
  spa::FlockingEnv fresh;
  const spa::AgentArray first = fresh.reset(3);
  CHECK((trace.steps[0].observations == first).all());
  if (trace.length() >= 2) {
    spa::AgentArray a0 = trace.steps[0].actions;
    CHECK((trace.steps[1].observations == fresh.step(a0).observations).all());
  }

  const spa::Json j = spa::to_json(trace);
  CHECK(j.at("seed") == 3);
  CHECK(j.at("length") == trace.length());
  CHECK(j.at("steps").size() == static_cast<std::size_t>(trace.length()));
  CHECK(j.at("discs").size() == 5);
  CHECK(j.at("squares").size() == 5);
  CHECK(j.at("steps")[0].at("reward_terms")[0].size() == 6);
  CHECK(j.at("steps")[0].at("observations")[1].size() == static_cast<std::size_t>(first.cols()));
  CHECK(j.at("steps")[0].at("observations")[1][0] == first(1, 0));
  CHECK(j.at("reward_term_names")[3] == "cross");
  CHECK(j.at("outcome") == spa::outcome_name(trace.outcome));
}

TEST_CASE("render_svg draws Fig. 4: map, obstacles, target, starts, trajectories", "[render]") {
  spa::RenderOptions o;
  o.map_px = 100;  // 1 SVG px per world px
  o.margin_px = 0;
  o.title = "MADDPG <seed 9>";
  const std::string svg = spa::render_svg(hand_trace(), o);
  CHECK_THAT(svg, Catch::StartsWith("<?xml"));
  CHECK_THAT(svg, Catch::EndsWith("</svg>\n"));
  CHECK_THAT(svg, Catch::Contains("MADDPG &lt;seed 9&gt;"));  // escaped title
  CHECK_THAT(svg, Catch::Contains("seed 9: collision after 2 steps"));
  // y up: world (50, 80) is 20 px below the top of the map, which starts under the 24 px title
  CHECK_THAT(svg, Catch::Contains("<circle cx=\"50.00\" cy=\"44.00\" r=\"10.00\" fill=\"black\"/>"));
  // the square [45, 55] x [15, 25]: its top-left corner (45, 25) -> SVG y = 24 + 75 = 99
  CHECK_THAT(svg, Catch::Contains("<rect x=\"45.00\" y=\"99.00\" width=\"10.00\" height=\"10.00\" "
                                  "fill=\"black\"/>"));
  // trajectories: agent 0 from (10, 10) along y = 10 -> SVG y = 24 + 90 = 114, green first
  CHECK_THAT(svg, Catch::Contains("points=\"10.00,114.00 20.00,114.00 30.00,114.00\" fill=\"none\" "
                                  "stroke=\"#2ca02c\""));
  CHECK_THAT(svg, Catch::Contains("stroke=\"#8e44ad\""));
  CHECK(count(svg, "<polyline") == 2);
  // the target (3 px) is enlarged to the 10 px marker, centred on (90, 50) -> (90, 74)
  CHECK_THAT(svg, Catch::Contains("<rect x=\"85.00\" y=\"69.00\" width=\"10.00\" height=\"10.00\" "
                                  "fill=\"red\"/>"));
  CHECK(count(svg, "stroke=\"blue\"") == 2);  // circled starts
}

TEST_CASE("render_svg of a recorded episode and side by side", "[render]") {
  spa::FlockingEnv env;
  TowardTarget policy;
  const EpisodeTrace a = spa::record_episode(env, policy, 4);
  const EpisodeTrace b = spa::record_episode(env, policy, 5);
  const std::string one = spa::render_svg(a);
  CHECK(count(one, "<polyline") == 3);
  CHECK(count(one, "fill=\"black\"") == 10);
  CHECK(count(one, "fill=\"red\"") == 1);
  CHECK_THAT(one, Catch::Contains("stroke=\"#ff7f0e\""));  // the third agent is orange

  spa::RenderOptions o;
  o.title = "seed 4 vs 5";
  const std::string two = spa::render_svg_side_by_side(a, b, o);
  CHECK(count(two, "<polyline") == 6);
  CHECK(count(two, "fill=\"black\"") == 20);
  CHECK_THAT(two, Catch::Contains("(a) toward-target"));
  CHECK_THAT(two, Catch::Contains("(b) toward-target"));
  CHECK_THAT(two, Catch::Contains("seed 4 vs 5"));
  // two panels of 540 + 2 * 24 px
  CHECK_THAT(two, Catch::Contains("width=\"1176.00\""));
  const std::string named = spa::render_svg_side_by_side(a, b, o, "MADDPG", "SPA-MARL");
  CHECK_THAT(named, Catch::Contains(">MADDPG<"));
  CHECK_THAT(named, Catch::Contains(">SPA-MARL<"));
}
