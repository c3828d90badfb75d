#include "spa/mpe_spread/mpe_spread_render.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "spa/core/xml.hpp"

namespace spa {

SpreadTrace record_spread_episode(MpeSpreadEnv& env, Policy& policy, std::uint64_t seed) {
  SpreadTrace t;
  t.seed = seed;
  t.policy = policy.name();
  t.agent_size = env.config().agent_size;
  t.coverage_threshold = env.config().coverage_threshold;
  AgentArray obs = env.reset(seed);
  t.landmarks = env.state().landmark_pos;
  t.positions.push_back(env.state().agent_pos);
  AgentArray actions;
  for (;;) {
    policy.act(obs, actions);
    const StepResult& r = env.step(actions);
    t.positions.push_back(env.state().agent_pos);
    t.team_return.push_back(r.rewards.mean());
    obs = r.observations;
    if (r.terminated || r.truncated) {
      t.outcome = static_cast<SpreadOutcome>(r.outcome);
      break;
    }
  }
  return t;
}

Json to_json(const SpreadTrace& t) {
  auto rows = [](const Eigen::ArrayX2d& a) {
    Json j = Json::array();
    for (Eigen::Index i = 0; i < a.rows(); ++i) j.push_back({a(i, 0), a(i, 1)});
    return j;
  };
  Json steps = Json::array();
  for (const auto& p : t.positions) steps.push_back(rows(p));
  return Json{{"seed", t.seed},
              {"policy", t.policy},
              {"agent_size", t.agent_size},
              {"coverage_threshold", t.coverage_threshold},
              {"landmarks", rows(t.landmarks)},
              {"agent_positions", steps},
              {"team_reward", t.team_return},
              {"outcome", spread_outcome_name(t.outcome)}};
}

std::string render_spread_svg(const SpreadTrace& t, const std::string& title) {
  double extent = 1.0;
  auto grow = [&](const Eigen::ArrayX2d& a) {
    if (a.size() > 0) extent = std::max(extent, a.abs().maxCoeff() + t.agent_size);
  };
  grow(t.landmarks);
  for (const auto& p : t.positions) grow(p);
  const double side = 480.0, margin = 20.0, top = title.empty() ? margin : margin + 24.0;
  const double scale = side / (2.0 * extent);
  auto x = [&](double v) { return margin + (v + extent) * scale; };
  auto y = [&](double v) { return top + (extent - v) * scale; };  // y up, as MPE draws it
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
                                   "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" font-family=\"sans-serif\">\n",
      side + 2 * margin, top + side + margin);
  s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"#fafafa\" stroke=\"#999\"/>\n",
                   margin, top, side, side);
  if (!title.empty())
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"15\">{}</text>\n", margin, margin + 12.0,
                     xml_escape(title + " (" + spread_outcome_name(t.outcome) + ", " + std::to_string(t.steps()) +
                                " steps)"));
  for (Eigen::Index l = 0; l < t.landmarks.rows(); ++l)
    s += fmt::format(
        "<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" fill=\"none\" stroke=\"#333\" stroke-dasharray=\"3 2\"/>"
        "<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"3\" fill=\"#333\"/>\n",
        x(t.landmarks(l, 0)), y(t.landmarks(l, 1)), t.coverage_threshold * scale, x(t.landmarks(l, 0)),
        y(t.landmarks(l, 1)));
  if (!t.positions.empty())
    for (Eigen::Index i = 0; i < t.positions.front().rows(); ++i) {
      const char* colour = kColours[i % 10];
      std::string path;
      for (const auto& p : t.positions) path += fmt::format("{}{:.2f},{:.2f}", path.empty() ? "" : " ", x(p(i, 0)), y(p(i, 1)));
      s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"/>\n", path, colour);
      const auto& last = t.positions.back();
      s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" fill=\"{}\" fill-opacity=\"0.45\" stroke=\"{}\"/>\n",
                       x(last(i, 0)), y(last(i, 1)), t.agent_size * scale, colour, colour);
    }
  s += "</svg>\n";
  return s;
}

}  // namespace spa
