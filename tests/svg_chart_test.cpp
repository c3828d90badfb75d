#include <catch2/catch.hpp>

#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "spa/plot/svg_chart.hpp"

namespace {

std::vector<double> tick_values(const spa::AxisRange& axis) {
  std::vector<double> v;
  for (const auto& t : axis.ticks) v.push_back(t.value);
  return v;
}

std::vector<std::string> tick_labels(const spa::AxisRange& axis) {
  std::vector<std::string> v;
  for (const auto& t : axis.ticks) v.push_back(t.label);
  return v;
}

// Every opening tag is closed in order; self-closing tags count as both. Returns the first
// problem, or "" when the document is balanced.
std::string unbalanced(const std::string& svg) {
  std::vector<std::string> stack;
  const std::regex tag(R"(<(/?)([A-Za-z][A-Za-z0-9]*)[^>]*?(/?)>)");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tag); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    const bool closing = m[1].length() > 0;
    const bool self_closing = m[3].length() > 0;
    const std::string name = m[2];
    if (self_closing) continue;
    if (!closing) {
      stack.push_back(name);
    } else {
      if (stack.empty() || stack.back() != name) return "unexpected </" + name + ">";
      stack.pop_back();
    }
  }
  return stack.empty() ? "" : "unclosed <" + stack.back() + ">";
}

spa::LineChart two_series_chart() {
  spa::LineChart chart;
  chart.title = "Success rate";
  chart.x_label = "training episodes";
  chart.y_label = "success rate";
  chart.y_axis.scale = spa::AxisScale::kFifthRoot;
  chart.y_min = 0.0;
  chart.y_max = 1.0;
  spa::Series a;
  a.label = "spa-marl";
  a.x = {0, 5000, 10000, 15000};
  a.y = {0.0, 0.1, 0.4, 0.6};
  a.lower = {0.0, 0.05, 0.3, 0.55};
  a.upper = {0.0, 0.15, 0.5, 0.65};
  spa::Series b;
  b.label = "maddpg <&>";
  b.x = {0, 5000, 10000, 15000};
  b.y = {0.0, 0.01, 0.05, 0.2};
  chart.series = {a, b};
  return chart;
}

}  // namespace

TEST_CASE("fifth root and symlog on hand-computed values", "[svg_chart]") {
  // 0.5^5 = 1/32 = 0.03125 (0.032^(1/5) is 0.5024, not 0.5)
  CHECK(spa::fifth_root(0.03125) == Approx(0.5));
  CHECK(spa::fifth_root(0.00032) == Approx(0.2));
  CHECK(spa::fifth_root(32.0) == Approx(2.0));
  CHECK(spa::fifth_root(1.0) == Approx(1.0));
  CHECK(spa::fifth_root(0.0) == 0.0);
  CHECK(spa::fifth_root(-0.03125) == Approx(-0.5));
  CHECK(spa::symlog(99.0, 1.0) == Approx(2.0));
  CHECK(spa::symlog(-9.0, 1.0) == Approx(-1.0));
  CHECK(spa::symlog(0.0, 1.0) == 0.0);
  CHECK(spa::symlog(90.0, 10.0) == Approx(1.0));  // 1 + 90/10 = 10
  CHECK(spa::symlog_inverse(2.0, 1.0) == Approx(99.0));
  CHECK(spa::symlog_inverse(-1.0, 1.0) == Approx(-9.0));

  spa::AxisTransform root{spa::AxisScale::kFifthRoot, 1.0};
  CHECK(root.forward(0.03125) == Approx(0.5));
  CHECK(root.inverse(0.5) == Approx(0.03125));
  spa::AxisTransform sym{spa::AxisScale::kSymlog, 2.0};
  CHECK(sym.forward(18.0) == Approx(1.0));  // log10(1 + 18/2)
  CHECK(sym.inverse(sym.forward(-37.5)) == Approx(-37.5));
  CHECK(spa::AxisTransform{}.forward(-3.25) == -3.25);
}

TEST_CASE("tick labels are short", "[svg_chart]") {
  CHECK(spa::format_tick(0.0) == "0");
  CHECK(spa::format_tick(-0.0) == "0");
  CHECK(spa::format_tick(0.05) == "0.05");
  CHECK(spa::format_tick(0.001) == "0.001");
  CHECK(spa::format_tick(250.0) == "250");
  CHECK(spa::format_tick(-10.0) == "-10");
  CHECK(spa::format_tick(2500.0) == "2500");
  CHECK(spa::format_tick(15000.0) == "15k");
  CHECK(spa::format_tick(12500.0) == "12.5k");
  CHECK(spa::format_tick(2e6) == "2M");
  CHECK(spa::format_tick(2500.0, 15000.0) == "2.5k");  // the axis reaches 15k
  CHECK(spa::format_tick(0.0, 15000.0) == "0");
}

TEST_CASE("linear ticks are nice steps covering the data", "[svg_chart]") {
  const auto axis = spa::make_axis(spa::AxisTransform{}, 500.0, 15000.0, 6);
  CHECK(axis.lo == 0.0);
  CHECK(axis.hi == 15000.0);
  CHECK(tick_values(axis) == std::vector<double>{0, 2500, 5000, 7500, 10000, 12500, 15000});
  CHECK(tick_labels(axis) == std::vector<std::string>{"0", "2.5k", "5k", "7.5k", "10k", "12.5k", "15k"});

  const auto small = spa::make_axis(spa::AxisTransform{}, -0.3, 0.7, 6);
  CHECK(small.lo == Approx(-0.5));  // steps of 0.25 give exactly the 6 ticks asked for
  CHECK(small.hi == Approx(0.75));
  CHECK(small.ticks.size() == 6);
  CHECK(tick_labels(small)[2] == "0");  // no "-5.55e-17"

  // a flat series still gets an axis with some height
  const auto flat = spa::make_axis(spa::AxisTransform{}, 3.0, 3.0, 6);
  CHECK(flat.lo < 3.0);
  CHECK(flat.hi > 3.0);
}

TEST_CASE("fifth-root ticks are those of the paper's success-rate axis", "[svg_chart]") {
  const spa::AxisTransform root{spa::AxisScale::kFifthRoot, 1.0};
  const auto axis = spa::make_axis(root, 0.0, 1.0);
  CHECK(axis.lo == 0.0);
  CHECK(axis.hi == 1.0);
  CHECK(tick_labels(axis) ==
        std::vector<std::string>{"0", "0.001", "0.01", "0.05", "0.1", "0.25", "0.5", "1"});

  // data up to 0.6 widen to the next tick value
  const auto partial = spa::make_axis(root, 0.0, 0.6);
  CHECK(partial.hi == 1.0);
}

TEST_CASE("symlog ticks are decades of linthresh, with 2s and 5s on a short axis", "[svg_chart]") {
  const spa::AxisTransform sym{spa::AxisScale::kSymlog, 1.0};
  const auto wide = spa::make_axis(sym, -900.0, 50.0);
  CHECK(wide.lo == -1000.0);
  CHECK(wide.hi == 50.0);
  // decades only (plus the axis end 50), 2s and 5s dropped on a long axis
  CHECK(tick_values(wide) == std::vector<double>{-1000, -100, -10, -1, 0, 1, 10, 50});

  // a reward curve from -30 to -5 spans one decade: 2s and 5s fill in
  const auto narrow = spa::make_axis(sym, -30.0, -5.0);
  CHECK(narrow.lo == -50.0);
  CHECK(narrow.hi == -5.0);
  CHECK(tick_values(narrow) == std::vector<double>{-50, -20, -10, -5});

  const spa::AxisTransform sym10{spa::AxisScale::kSymlog, 10.0};
  const auto scaled = spa::make_axis(sym10, -1000.0, 0.0);
  CHECK(tick_values(scaled) == std::vector<double>{-1000, -100, -10, 0});

  CHECK_THROWS_AS(spa::make_axis(spa::AxisTransform{spa::AxisScale::kSymlog, 0.0}, 0, 1),
                  std::invalid_argument);
}

TEST_CASE("non-linear ticks never crowd each other", "[svg_chart]") {
  for (const auto& tr : {spa::AxisTransform{spa::AxisScale::kFifthRoot, 1.0},
                         spa::AxisTransform{spa::AxisScale::kSymlog, 1.0}}) {
    for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
             {0, 1}, {-1, 1}, {0, 37}, {-250, -3}, {-0.4, 0.2}, {1e-4, 2e-3}}) {
      const auto axis = spa::make_axis(tr, lo, hi);
      REQUIRE(axis.ticks.size() >= 2);
      CHECK(axis.lo <= lo);
      CHECK(axis.hi >= hi);
      const double span = tr.forward(axis.hi) - tr.forward(axis.lo);
      for (std::size_t i = 1; i < axis.ticks.size(); ++i)
        CHECK(tr.forward(axis.ticks[i].value) - tr.forward(axis.ticks[i - 1].value) >= 0.059 * span);
    }
  }
}

TEST_CASE("a chart is a well-formed SVG with its title, legend and series", "[svg_chart]") {
  const std::string svg = spa::render_svg(two_series_chart());
  CHECK(svg.rfind("<svg", 0) == 0);
  CHECK(svg.find("xmlns=\"http://www.w3.org/2000/svg\"") != std::string::npos);
  CHECK(unbalanced(svg).empty());
  CHECK(svg.find(">Success rate</text>") != std::string::npos);
  CHECK(svg.find(">spa-marl</text>") != std::string::npos);
  CHECK(svg.find(">maddpg &lt;&amp;&gt;</text>") != std::string::npos);  // escaped
  CHECK(svg.find(">training episodes</text>") != std::string::npos);
  CHECK(svg.find(">0.05</text>") != std::string::npos);  // a fifth-root tick label
  CHECK(svg.find(">15k</text>") != std::string::npos);
  // one band (only spa-marl has one), two lines in the first two palette colours
  std::size_t polygons = 0;
  for (auto p = svg.find("<polygon"); p != std::string::npos; p = svg.find("<polygon", p + 1)) ++polygons;
  CHECK(polygons == 1);
  CHECK(svg.find("stroke=\"" + spa::chart_palette()[0] + "\"") != std::string::npos);
  CHECK(svg.find("stroke=\"" + spa::chart_palette()[1] + "\"") != std::string::npos);
}

TEST_CASE("a figure shares one legend and one colour per label across panels", "[svg_chart]") {
  spa::Figure fig;
  fig.title = "Convergence";
  fig.subtitle = "line: mean over seeds; band: min to max over seeds";
  spa::LineChart success = two_series_chart();
  spa::LineChart reward = two_series_chart();
  reward.title = "Reward";
  reward.y_axis = {spa::AxisScale::kSymlog, 1.0};
  reward.y_min.reset();
  reward.y_max.reset();
  for (auto& s : reward.series) {
    for (auto& v : s.y) v = -30.0 + 40.0 * v;
    s.lower = s.upper = {};
  }
  reward.series[0].colour = "#123456";  // ignored: the first panel already gave spa-marl a colour
  fig.panels = {success, reward};
  const std::string svg = spa::render_svg(fig);
  CHECK(unbalanced(svg).empty());
  CHECK(svg.find(">Convergence</text>") != std::string::npos);
  CHECK(svg.find(fig.subtitle) != std::string::npos);
  CHECK(svg.find(">Reward</text>") != std::string::npos);
  CHECK(svg.find("#123456") == std::string::npos);
  // one legend entry per label, not per panel
  std::size_t entries = 0;
  for (auto p = svg.find(">spa-marl</text>"); p != std::string::npos; p = svg.find(">spa-marl</text>", p + 1))
    ++entries;
  CHECK(entries == 1);
  CHECK(svg.find("clip-path=\"url(#plot-area-0)\"") != std::string::npos);
  CHECK(svg.find("clip-path=\"url(#plot-area-1)\"") != std::string::npos);
}

TEST_CASE("missing values break a line instead of joining across them", "[svg_chart]") {
  spa::LineChart chart;
  spa::Series s;
  s.label = "gappy";
  s.x = {0, 1, 2, 3, 4};
  s.y = {0, 1, std::nan(""), 3, 4};
  chart.series = {s};
  const std::string svg = spa::render_svg(chart);
  std::size_t lines = 0;
  for (auto p = svg.find("<polyline"); p != std::string::npos; p = svg.find("<polyline", p + 1)) ++lines;
  CHECK(lines == 2);
  CHECK(svg.find("nan") == std::string::npos);
}

TEST_CASE("a series whose arrays disagree in length is refused with its label", "[svg_chart]") {
  spa::LineChart chart;
  spa::Series s;
  s.label = "short";
  s.x = {0, 1, 2};
  s.y = {0, 1};
  chart.series = {s};
  CHECK_THROWS_WITH(spa::render_svg(chart), Catch::Contains("'short'") && Catch::Contains("y has 2"));
  chart.series[0].y = {0, 1, 2};
  chart.series[0].lower = {0, 1, 2};
  CHECK_THROWS_WITH(spa::render_svg(chart), Catch::Contains("both lower and upper"));
  CHECK_THROWS_AS(spa::render_svg(spa::Figure{}), std::invalid_argument);
}
