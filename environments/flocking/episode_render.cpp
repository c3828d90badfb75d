#include "spa/flocking/episode_render.hpp"

#include "spa/core/xml.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace spa {

// --- recording ------------------------------------------------------------------------------

EpisodeTrace record_episode(FlockingEnv& env, Policy& policy, std::uint64_t seed) {
  const AgentArray* obs = &env.reset(seed);
  const FlockingState& s = env.state();
  const FlockingModel& m = env.model();

  EpisodeTrace trace;
  trace.seed = seed;
  trace.policy = policy.name();
  trace.map_size_px = m.map;
  trace.unit_px = m.unit;
  trace.agent_radius_px = m.agent_radius;
  trace.target_size_px = 2.0 * m.target_half;
  trace.target = s.target;
  trace.start_positions = s.positions;
  trace.disc_centres = s.disc_centres;
  trace.disc_radii = s.disc_radii;
  trace.square_centres = s.square_centres;
  trace.square_half_sides = s.square_half_sides;
  trace.steps.reserve(m.episode_steps);

  AgentArray actions;
  for (;;) {
    policy.act(*obs, actions);
    // the step overwrites the observations *obs points to
    TraceStep step;
    step.observations = *obs;
    const StepResult& r = env.step(actions);
    step.positions = s.positions;
    step.velocities = s.velocities;
    step.actions = actions;
    step.reward_terms = r.reward_terms;
    step.rewards = r.rewards;
    step.outcome = static_cast<Outcome>(r.outcome);
    trace.steps.push_back(std::move(step));
    obs = &r.observations;
    if (r.terminated || r.truncated) break;
  }
  trace.outcome = trace.steps.back().outcome;
  return trace;
}

// --- JSON -----------------------------------------------------------------------------------

namespace {

Json rows_json(const AgentArray& a) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index k = 0; k < a.cols(); ++k) row.push_back(a(i, k));
    out.push_back(std::move(row));
  }
  return out;
}

Json vector_json(const Eigen::ArrayXd& a) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < a.size(); ++i) out.push_back(a[i]);
  return out;
}

}  // namespace

Json to_json(const EpisodeTrace& trace) {
  Json discs = Json::array();
  for (Eigen::Index k = 0; k < trace.disc_radii.size(); ++k)
    discs.push_back({{"centre", {trace.disc_centres(k, 0), trace.disc_centres(k, 1)}},
                     {"radius", trace.disc_radii[k]}});
  Json squares = Json::array();
  for (Eigen::Index k = 0; k < trace.square_half_sides.size(); ++k)
    squares.push_back({{"centre", {trace.square_centres(k, 0), trace.square_centres(k, 1)}},
                       {"half_side", trace.square_half_sides[k]}});
  Json names = Json::array();
  for (const auto& name : reward_term_names()) names.push_back(std::string(name));

  Json steps = Json::array();
  for (std::size_t t = 0; t < trace.steps.size(); ++t) {
    const TraceStep& s = trace.steps[t];
    steps.push_back({{"t", t + 1},
                     {"positions", rows_json(s.positions)},
                     {"velocities", rows_json(s.velocities)},
                     {"observations", rows_json(s.observations)},
                     {"actions", rows_json(s.actions)},
                     {"reward_terms", rows_json(s.reward_terms)},
                     {"rewards", vector_json(s.rewards)},
                     {"outcome", outcome_name(s.outcome)}});
  }
  return Json{{"seed", trace.seed},
              {"policy", trace.policy},
              {"map_size_px", trace.map_size_px},
              {"unit_px", trace.unit_px},
              {"agent_radius_px", trace.agent_radius_px},
              {"target_size_px", trace.target_size_px},
              {"target", {trace.target.x(), trace.target.y()}},
              {"start_positions", rows_json(trace.start_positions)},
              {"discs", std::move(discs)},
              {"squares", std::move(squares)},
              {"reward_term_names", std::move(names)},
              {"steps", std::move(steps)},
              {"outcome", outcome_name(trace.outcome)},
              {"length", trace.length()}};
}

// --- SVG ------------------------------------------------------------------------------------

namespace {

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", x);
  return buf;
}

constexpr double kTitleHeight = 24.0;
constexpr double kCaptionHeight = 20.0;

// the panel's height in SVG px for these options
double panel_height(const RenderOptions& o, bool has_title) {
  return o.margin_px * 2.0 + o.map_px + (has_title ? kTitleHeight : 0.0) +
         (o.caption ? kCaptionHeight : 0.0);
}

// draws one episode with its top-left corner at (x0, y0)
void append_panel(std::string& svg, const EpisodeTrace& trace, const RenderOptions& o, double x0,
                  double y0, const std::string& title) {
  if (!(trace.map_size_px > 0.0))
    throw std::invalid_argument("render_svg: the trace has map_size_px = " +
                                std::to_string(trace.map_size_px) + ": expected > 0");
  const double scale = o.map_px / trace.map_size_px;
  const double left = x0 + o.margin_px;
  const double top = y0 + o.margin_px + (title.empty() ? 0.0 : kTitleHeight);
  // world px, y up -> SVG px, y down
  auto sx = [&](double x) { return num(left + x * scale); };
  auto sy = [&](double y) { return num(top + (trace.map_size_px - y) * scale); };

  if (!title.empty())
    svg += "<text x=\"" + num(left + 0.5 * o.map_px) + "\" y=\"" + num(top - 8.0) +
           "\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"15\">" +
           xml_escape(title) + "</text>\n";

  svg += "<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(o.map_px) +
         "\" height=\"" + num(o.map_px) + "\" fill=\"white\" stroke=\"black\" stroke-width=\"2\"/>\n";

  for (Eigen::Index k = 0; k < trace.disc_radii.size(); ++k)
    svg += "<circle cx=\"" + sx(trace.disc_centres(k, 0)) + "\" cy=\"" +
           sy(trace.disc_centres(k, 1)) + "\" r=\"" + num(trace.disc_radii[k] * scale) +
           "\" fill=\"black\"/>\n";
  for (Eigen::Index k = 0; k < trace.square_half_sides.size(); ++k) {
    const double h = trace.square_half_sides[k];
    svg += "<rect x=\"" + sx(trace.square_centres(k, 0) - h) + "\" y=\"" +
           sy(trace.square_centres(k, 1) + h) + "\" width=\"" + num(2.0 * h * scale) +
           "\" height=\"" + num(2.0 * h * scale) + "\" fill=\"black\"/>\n";
  }

  // the target is far smaller than a pixel of the drawing: enlarged, as in the paper
  const double side = std::max(o.target_marker_px, trace.target_size_px * scale);
  svg += "<rect x=\"" + num(left + trace.target.x() * scale - 0.5 * side) + "\" y=\"" +
         num(top + (trace.map_size_px - trace.target.y()) * scale - 0.5 * side) + "\" width=\"" +
         num(side) + "\" height=\"" + num(side) + "\" fill=\"red\"/>\n";

  const Eigen::Index n = trace.start_positions.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string& colour = o.agent_colours.empty()
                                    ? std::string("gray")
                                    : o.agent_colours[i % o.agent_colours.size()];
    std::string points = sx(trace.start_positions(i, 0)) + "," + sy(trace.start_positions(i, 1));
    for (const TraceStep& step : trace.steps)
      points += " " + sx(step.positions(i, 0)) + "," + sy(step.positions(i, 1));
    svg += "<polyline points=\"" + points + "\" fill=\"none\" stroke=\"" + colour +
           "\" stroke-width=\"" + num(o.line_width_px) + "\" stroke-linejoin=\"round\"/>\n";
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string cx = sx(trace.start_positions(i, 0));
    const std::string cy = sy(trace.start_positions(i, 1));
    svg += "<circle cx=\"" + cx + "\" cy=\"" + cy + "\" r=\"" +
           num(std::max(2.0, trace.agent_radius_px * scale)) + "\" fill=\"blue\"/>\n";
    svg += "<circle cx=\"" + cx + "\" cy=\"" + cy + "\" r=\"" + num(o.start_circle_px) +
           "\" fill=\"none\" stroke=\"blue\" stroke-width=\"1\"/>\n";
  }

  if (o.caption) {
    const std::string caption = "seed " + std::to_string(trace.seed) + ": " +
                                outcome_name(trace.outcome) + " after " +
                                std::to_string(trace.length()) + " steps";
    svg += "<text x=\"" + num(left + 0.5 * o.map_px) + "\" y=\"" + num(top + o.map_px + 16.0) +
           "\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"12\">" +
           xml_escape(caption) + "</text>\n";
  }
}

std::string svg_header(double width, double height) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
         "width=\"" + num(width) + "\" height=\"" + num(height) + "\" viewBox=\"0 0 " + num(width) +
         " " + num(height) + "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

}  // namespace

std::string render_svg(const EpisodeTrace& trace, const RenderOptions& options) {
  const double width = options.map_px + 2.0 * options.margin_px;
  const double height = panel_height(options, !options.title.empty());
  std::string svg = svg_header(width, height);
  append_panel(svg, trace, options, 0.0, 0.0, options.title);
  svg += "</svg>\n";
  return svg;
}

std::string render_svg_side_by_side(const EpisodeTrace& left, const EpisodeTrace& right,
                                    const RenderOptions& options, const std::string& left_title,
                                    const std::string& right_title) {
  const std::string a = left_title.empty() ? "(a) " + left.policy : left_title;
  const std::string b = right_title.empty() ? "(b) " + right.policy : right_title;
  const double panel_width = options.map_px + 2.0 * options.margin_px;
  const double head = options.title.empty() ? 0.0 : kTitleHeight + 8.0;
  const double height = head + panel_height(options, true);
  std::string svg = svg_header(2.0 * panel_width, height);
  if (!options.title.empty())
    svg += "<text x=\"" + num(panel_width) + "\" y=\"" + num(kTitleHeight) +
           "\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"17\">" +
           xml_escape(options.title) + "</text>\n";
  append_panel(svg, left, options, 0.0, head, a);
  append_panel(svg, right, options, panel_width, head, b);
  svg += "</svg>\n";
  return svg;
}

}  // namespace spa
