#include "spa/plot/svg_chart.hpp"

#include "spa/core/xml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace spa {

double fifth_root(double y) { return std::copysign(std::pow(std::abs(y), 0.2), y); }

double symlog(double y, double linthresh) {
  return std::copysign(std::log10(1.0 + std::abs(y) / linthresh), y);
}

double symlog_inverse(double t, double linthresh) {
  return std::copysign(linthresh * (std::pow(10.0, std::abs(t)) - 1.0), t);
}

double AxisTransform::forward(double y) const {
  switch (scale) {
    case AxisScale::kFifthRoot: return fifth_root(y);
    case AxisScale::kSymlog: return symlog(y, linthresh);
    case AxisScale::kLinear: break;
  }
  return y;
}

double AxisTransform::inverse(double t) const {
  switch (scale) {
    case AxisScale::kFifthRoot: return std::copysign(std::pow(std::abs(t), 5.0), t);
    case AxisScale::kSymlog: return symlog_inverse(t, linthresh);
    case AxisScale::kLinear: break;
  }
  return t;
}

std::string format_tick(double value, double axis_max_abs) {
  if (value == 0.0) return "0";  // also -0
  // one suffix for the whole axis, so that 2.5k sits beside 10k rather than 2500
  const double a = std::max(std::abs(value), std::abs(axis_max_abs));
  char buf[48];
  // rounded first so that 999 999.9 reads "1M", not "1e+03k"
  if (a >= 999'999.5)
    std::snprintf(buf, sizeof buf, "%.4gM", value / 1e6);
  else if (a >= 9'999.5)
    std::snprintf(buf, sizeof buf, "%.4gk", value / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.4g", value);
  return buf;
}

namespace {

// a non-linear tick closer than this fraction of the axis to a kept one is dropped
constexpr double kMinTickGap = 0.06;

// what survives the thinning first: the axis ends, then 0, then decades, then 5s, then 2s
enum TickRank : int { kEnd = 0, kZero, kDecade, kFive, kTwo };

struct Candidate {
  double value;
  int rank;
};

// The 1, 2, 2.5 or 5 x 10^k step whose tick count over [lo, hi] comes closest to the target.
double nice_step(double lo, double hi, int target_ticks) {
  const double raw = (hi - lo) / std::max(1, target_ticks - 1);
  const int k0 = static_cast<int>(std::floor(std::log10(raw)));
  double best = 0.0;
  long best_miss = 0;
  for (int k = k0 - 1; k <= k0 + 1; ++k) {
    for (double m : {1.0, 2.0, 2.5, 5.0}) {
      const double step = m * std::pow(10.0, k);
      const long n = std::lround(std::ceil(hi / step - 1e-9) - std::floor(lo / step + 1e-9)) + 1;
      const long miss = std::abs(n - target_ticks);
      // ties go to the larger step (fewer labels); steps grow through the loops
      if (best == 0.0 || miss <= best_miss) {
        best = step;
        best_miss = miss;
      }
    }
  }
  return best;
}

AxisRange linear_axis(double lo, double hi, int target_ticks) {
  if (!(hi > lo)) {
    const double pad = lo == 0.0 ? 1.0 : std::abs(lo) * 0.1;
    lo -= pad;
    hi += pad;
  }
  const double step = nice_step(lo, hi, target_ticks);
  // the epsilons keep a bound that is already a multiple of the step from growing by one step
  AxisRange r;
  r.lo = std::floor(lo / step + 1e-9) * step;
  r.hi = std::ceil(hi / step - 1e-9) * step;
  const double max_abs = std::max(std::abs(r.lo), std::abs(r.hi));
  const long n = std::lround((r.hi - r.lo) / step);
  for (long i = 0; i <= n; ++i) {
    double v = r.lo + static_cast<double>(i) * step;
    if (std::abs(v) < step * 1e-9) v = 0.0;
    r.ticks.push_back({v, format_tick(v, max_abs)});
  }
  return r;
}

// Magnitudes a non-linear axis may put ticks at, as many decades as the data need.
std::vector<Candidate> ladder(const AxisTransform& tr, double max_abs) {
  std::vector<Candidate> mags;
  if (tr.scale == AxisScale::kFifthRoot) {
    // fine steps (1, 2.5, 5) in the top decade and the one below, where the root compresses
    // least; only 5 and then bare decades further down, where it spreads values out
    const int top = static_cast<int>(std::ceil(std::log10(max_abs) - 1e-12));
    for (int k = top - 3; k <= top; ++k) {
      const double d = std::pow(10.0, k);
      mags.push_back({d, kDecade});
      if (k >= top - 2) mags.push_back({5.0 * d, kFive});
      if (k >= top - 1) mags.push_back({2.5 * d, kTwo});
    }
  } else {
    const int top = std::max(0, static_cast<int>(std::ceil(std::log10(max_abs / tr.linthresh) - 1e-12)));
    for (int k = 0; k <= top; ++k) {
      const double d = tr.linthresh * std::pow(10.0, k);
      mags.push_back({d, kDecade});
      mags.push_back({2.0 * d, kTwo});
      mags.push_back({5.0 * d, kFive});
    }
  }
  std::vector<Candidate> all{{0.0, kZero}};
  for (const auto& m : mags) {
    all.push_back(m);
    all.push_back({-m.value, m.rank});
  }
  std::sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) { return a.value < b.value; });
  return all;
}

AxisRange nonlinear_axis(const AxisTransform& tr, double lo, double hi) {
  if (lo == 0.0 && hi == 0.0) {
    if (tr.scale == AxisScale::kFifthRoot) hi = 1.0;
    else { lo = -tr.linthresh; hi = tr.linthresh; }
  }
  const std::vector<Candidate> cands = ladder(tr, std::max(std::abs(lo), std::abs(hi)));
  // widen outward to the nearest candidates (the ladder always reaches past max |value|)
  std::size_t ilo = 0;
  std::size_t ihi = cands.size() - 1;
  const double tol = 1e-9 * std::max(std::abs(lo), std::abs(hi));
  for (std::size_t i = 0; i < cands.size(); ++i) {
    if (cands[i].value <= lo + tol) ilo = i;
  }
  for (std::size_t i = cands.size(); i-- > 0;) {
    if (cands[i].value >= hi - tol) ihi = i;
  }
  if (ihi <= ilo) {
    if (ilo + 1 < cands.size()) ihi = ilo + 1;
    else ilo = ihi - 1;
  }
  AxisRange r;
  r.lo = cands[ilo].value;
  r.hi = cands[ihi].value;

  std::vector<Candidate> in_range(cands.begin() + static_cast<long>(ilo),
                                  cands.begin() + static_cast<long>(ihi) + 1);
  in_range.front().rank = kEnd;
  in_range.back().rank = kEnd;
  if (tr.scale == AxisScale::kSymlog) {
    // decades alone when there are enough of them: 2s and 5s would crowd a long axis
    const auto majors = std::count_if(in_range.begin(), in_range.end(),
                                      [](const Candidate& c) { return c.rank <= kDecade; });
    if (majors >= 4)
      in_range.erase(std::remove_if(in_range.begin(), in_range.end(),
                                    [](const Candidate& c) { return c.rank > kDecade; }),
                     in_range.end());
  }
  std::stable_sort(in_range.begin(), in_range.end(), [](const Candidate& a, const Candidate& b) {
    if (a.rank != b.rank) return a.rank < b.rank;
    return std::abs(a.value) > std::abs(b.value);
  });
  const double span = tr.forward(r.hi) - tr.forward(r.lo);
  std::vector<double> kept;
  for (const auto& c : in_range) {
    const double t = tr.forward(c.value);
    const bool clear = std::all_of(kept.begin(), kept.end(), [&](double k) {
      return std::abs(tr.forward(k) - t) >= kMinTickGap * span;
    });
    if (clear) kept.push_back(c.value);
  }
  std::sort(kept.begin(), kept.end());
  const double max_abs = std::max(std::abs(r.lo), std::abs(r.hi));
  for (double v : kept) r.ticks.push_back({v, format_tick(v, max_abs)});
  return r;
}

}  // namespace

AxisRange make_axis(const AxisTransform& transform, double data_lo, double data_hi,
                    int target_ticks) {
  if (transform.scale == AxisScale::kSymlog && !(transform.linthresh > 0.0))
    throw std::invalid_argument("invalid symlog linthresh = " + std::to_string(transform.linthresh) +
                                ": expected > 0");
  if (!std::isfinite(data_lo) || !std::isfinite(data_hi) || data_lo > data_hi) {
    data_lo = 0.0;
    data_hi = 1.0;
  }
  if (transform.scale == AxisScale::kLinear) return linear_axis(data_lo, data_hi, target_ticks);
  return nonlinear_axis(transform, data_lo, data_hi);
}

const std::vector<std::string>& chart_palette() {
  // Okabe & Ito, reordered so that the first colours contrast most on white; yellow last
  static const std::vector<std::string> palette{"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                "#E69F00", "#56B4E9", "#000000", "#F0E442"};
  return palette;
}

namespace {

constexpr double kOuterMargin = 16.0;
constexpr double kPanelGap = 12.0;
constexpr double kTickLength = 5.0;
constexpr double kBandOpacity = 0.18;
constexpr double kLineWidth = 2.0;

// an estimate of rendered text width: sans-serif glyphs average about 0.6 em
double text_width(const std::string& s, double font_size) {
  return 0.6 * font_size * static_cast<double>(s.size());
}


std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

struct LegendEntry {
  std::string label;
  std::string colour;
  bool band = false;
  bool dashed = false;  ///< a reference line's entry
};

constexpr const char* kReferenceColour = "#444444";
constexpr const char* kReferenceDash = "7 4";

void check_series(const Series& s) {
  const auto check = [&](const std::vector<double>& v, const char* name, bool may_be_empty) {
    if (v.size() == s.x.size() || (may_be_empty && v.empty())) return;
    throw std::invalid_argument("series '" + s.label + "': " + name + " has " +
                                std::to_string(v.size()) + " values for " +
                                std::to_string(s.x.size()) + " x values");
  };
  check(s.y, "y", false);
  check(s.lower, "lower", true);
  check(s.upper, "upper", true);
  if (s.lower.empty() != s.upper.empty())
    throw std::invalid_argument("series '" + s.label + "': a band needs both lower and upper");
}

// Pixel mapping of one panel's plot area.
struct PlotArea {
  double left, top, right, bottom;
  AxisRange x_axis, y_axis;
  AxisTransform y_transform;

  double px(double x) const {
    return left + (x - x_axis.lo) / (x_axis.hi - x_axis.lo) * (right - left);
  }
  double py(double y) const {
    const double t0 = y_transform.forward(y_axis.lo);
    const double t1 = y_transform.forward(y_axis.hi);
    return bottom - (y_transform.forward(y) - t0) / (t1 - t0) * (bottom - top);
  }
};

void data_range(const LineChart& chart, double& x_lo, double& x_hi, double& y_lo, double& y_hi) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  x_lo = y_lo = inf;
  x_hi = y_hi = -inf;
  const auto take_y = [&](double v) {
    if (!std::isfinite(v)) return;
    y_lo = std::min(y_lo, v);
    y_hi = std::max(y_hi, v);
  };
  for (const auto& s : chart.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i])) continue;
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      take_y(s.y[i]);
      if (!s.lower.empty()) {
        take_y(s.lower[i]);
        take_y(s.upper[i]);
      }
    }
  }
  for (const auto& r : chart.references) take_y(r.y);
  if (chart.y_min) y_lo = *chart.y_min;
  if (chart.y_max) y_hi = *chart.y_max;
}

// Runs of consecutive indices where `ok(i)` holds: a missing value breaks a line, not joins it.
template <class Ok>
std::vector<std::pair<std::size_t, std::size_t>> finite_runs(std::size_t n, Ok ok) {
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  std::size_t i = 0;
  while (i < n) {
    while (i < n && !ok(i)) ++i;
    const std::size_t start = i;
    while (i < n && ok(i)) ++i;
    if (i > start) runs.emplace_back(start, i);
  }
  return runs;
}

void render_panel(std::ostringstream& out, const LineChart& chart, int index, double x0, double y0,
                  const ChartStyle& style, const std::map<std::string, std::string>& colours) {
  const double fs = style.font_size;
  double x_lo, x_hi, y_lo, y_hi;
  data_range(chart, x_lo, x_hi, y_lo, y_hi);
  PlotArea a{};
  a.x_axis = make_axis(AxisTransform{}, x_lo, x_hi, 6);
  a.y_axis = make_axis(chart.y_axis, y_lo, y_hi, 6);
  a.y_transform = chart.y_axis;

  double tick_label_w = 0.0;
  for (const auto& t : a.y_axis.ticks) tick_label_w = std::max(tick_label_w, text_width(t.label, fs));
  const double last_x_label_w =
      a.x_axis.ticks.empty() ? 0.0 : text_width(a.x_axis.ticks.back().label, fs);
  a.left = x0 + 6.0 + fs + 10.0 + tick_label_w + 4.0 + kTickLength;
  a.right = x0 + style.panel_width - std::max(12.0, last_x_label_w / 2.0 + 4.0);
  a.top = y0 + (chart.title.empty() ? 10.0 : fs + 16.0);
  a.bottom = y0 + style.panel_height - (kTickLength + 4.0 + fs + 8.0 + fs + 6.0);
  const double mid_x = (a.left + a.right) / 2.0;
  const double mid_y = (a.top + a.bottom) / 2.0;

  out << "<g class=\"panel\">\n";
  if (!chart.title.empty())
    out << "<text x=\"" << num(mid_x) << "\" y=\"" << num(y0 + fs + 2.0)
        << "\" text-anchor=\"middle\" font-size=\"" << num(fs + 1.0) << "\" font-weight=\"bold\">"
        << xml_escape(chart.title) << "</text>\n";

  // grid first, so that everything else lies on top of it
  out << "<g stroke=\"#e6e6e6\" stroke-width=\"1\">\n";
  for (const auto& t : a.x_axis.ticks)
    out << "<line x1=\"" << num(a.px(t.value)) << "\" y1=\"" << num(a.top) << "\" x2=\""
        << num(a.px(t.value)) << "\" y2=\"" << num(a.bottom) << "\"/>\n";
  for (const auto& t : a.y_axis.ticks)
    out << "<line x1=\"" << num(a.left) << "\" y1=\"" << num(a.py(t.value)) << "\" x2=\""
        << num(a.right) << "\" y2=\"" << num(a.py(t.value)) << "\"/>\n";
  out << "</g>\n";

  // lines on the top edge (a success rate of 1) keep their full stroke width
  const std::string clip = "plot-area-" + std::to_string(index);
  out << "<defs><clipPath id=\"" << clip << "\"><rect x=\"" << num(a.left - kLineWidth) << "\" y=\""
      << num(a.top - kLineWidth) << "\" width=\"" << num(a.right - a.left + 2 * kLineWidth)
      << "\" height=\"" << num(a.bottom - a.top + 2 * kLineWidth) << "\"/></clipPath></defs>\n";

  out << "<g clip-path=\"url(#" << clip << ")\">\n";
  // every band before any line, so that no band veils another series' line
  for (const auto& s : chart.series) {
    if (s.lower.empty()) continue;
    const auto ok = [&](std::size_t i) {
      return std::isfinite(s.x[i]) && std::isfinite(s.lower[i]) && std::isfinite(s.upper[i]);
    };
    for (const auto& [b, e] : finite_runs(s.x.size(), ok)) {
      out << "<polygon fill=\"" << colours.at(s.label) << "\" fill-opacity=\"" << kBandOpacity
          << "\" stroke=\"none\" points=\"";
      for (std::size_t i = b; i < e; ++i) out << num(a.px(s.x[i])) << ',' << num(a.py(s.upper[i])) << ' ';
      for (std::size_t i = e; i-- > b;) out << num(a.px(s.x[i])) << ',' << num(a.py(s.lower[i])) << ' ';
      out << "\"/>\n";
    }
  }
  for (const auto& s : chart.series) {
    const auto ok = [&](std::size_t i) { return std::isfinite(s.x[i]) && std::isfinite(s.y[i]); };
    const std::string& colour = colours.at(s.label);
    for (const auto& [b, e] : finite_runs(s.x.size(), ok)) {
      if (e - b == 1) {
        out << "<circle cx=\"" << num(a.px(s.x[b])) << "\" cy=\"" << num(a.py(s.y[b]))
            << "\" r=\"2.5\" fill=\"" << colour << "\"/>\n";
        continue;
      }
      out << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << kLineWidth
          << "\" stroke-linejoin=\"round\" points=\"";
      for (std::size_t i = b; i < e; ++i) out << num(a.px(s.x[i])) << ',' << num(a.py(s.y[i])) << ' ';
      out << "\"/>\n";
    }
  }
  for (const auto& r : chart.references) {
    if (!std::isfinite(r.y)) continue;
    out << "<line class=\"reference\" x1=\"" << num(a.left) << "\" y1=\"" << num(a.py(r.y)) << "\" x2=\""
        << num(a.right) << "\" y2=\"" << num(a.py(r.y)) << "\" stroke=\"" << colours.at(r.label)
        << "\" stroke-width=\"" << kLineWidth << "\" stroke-dasharray=\"" << kReferenceDash << "\"/>\n";
  }
  out << "</g>\n";

  // frame, axes, ticks and their labels
  out << "<rect x=\"" << num(a.left) << "\" y=\"" << num(a.top) << "\" width=\"" << num(a.right - a.left)
      << "\" height=\"" << num(a.bottom - a.top) << "\" fill=\"none\" stroke=\"#bbbbbb\"/>\n";
  out << "<g stroke=\"#333333\" stroke-width=\"1\">\n";
  out << "<line x1=\"" << num(a.left) << "\" y1=\"" << num(a.bottom) << "\" x2=\"" << num(a.right)
      << "\" y2=\"" << num(a.bottom) << "\"/>\n";
  out << "<line x1=\"" << num(a.left) << "\" y1=\"" << num(a.top) << "\" x2=\"" << num(a.left)
      << "\" y2=\"" << num(a.bottom) << "\"/>\n";
  for (const auto& t : a.x_axis.ticks)
    out << "<line x1=\"" << num(a.px(t.value)) << "\" y1=\"" << num(a.bottom) << "\" x2=\""
        << num(a.px(t.value)) << "\" y2=\"" << num(a.bottom + kTickLength) << "\"/>\n";
  for (const auto& t : a.y_axis.ticks)
    out << "<line x1=\"" << num(a.left - kTickLength) << "\" y1=\"" << num(a.py(t.value)) << "\" x2=\""
        << num(a.left) << "\" y2=\"" << num(a.py(t.value)) << "\"/>\n";
  out << "</g>\n";
  out << "<g fill=\"#333333\" font-size=\"" << num(fs - 1.0) << "\">\n";
  for (const auto& t : a.x_axis.ticks)
    out << "<text x=\"" << num(a.px(t.value)) << "\" y=\"" << num(a.bottom + kTickLength + 3.0 + fs)
        << "\" text-anchor=\"middle\">" << xml_escape(t.label) << "</text>\n";
  for (const auto& t : a.y_axis.ticks)
    out << "<text x=\"" << num(a.left - kTickLength - 4.0) << "\" y=\"" << num(a.py(t.value) + 0.35 * fs)
        << "\" text-anchor=\"end\">" << xml_escape(t.label) << "</text>\n";
  out << "</g>\n";

  if (!chart.x_label.empty())
    out << "<text x=\"" << num(mid_x) << "\" y=\"" << num(y0 + style.panel_height - 6.0)
        << "\" text-anchor=\"middle\">" << xml_escape(chart.x_label) << "</text>\n";
  if (!chart.y_label.empty()) {
    const double lx = x0 + 6.0 + fs;
    out << "<text x=\"" << num(lx) << "\" y=\"" << num(mid_y) << "\" text-anchor=\"middle\" transform=\"rotate(-90 "
        << num(lx) << ' ' << num(mid_y) << ")\">" << xml_escape(chart.y_label) << "</text>\n";
  }
  out << "</g>\n";
}

}  // namespace

std::string render_svg(const Figure& figure, const ChartStyle& style) {
  if (figure.panels.empty()) throw std::invalid_argument("a figure needs at least one panel");
  const double fs = style.font_size;

  // one colour per label across all panels, so an algorithm looks the same in each
  std::map<std::string, std::string> colours;
  std::vector<LegendEntry> legend;
  const auto& palette = chart_palette();
  std::size_t next_colour = 0;
  for (const auto& panel : figure.panels) {
    for (const auto& s : panel.series) {
      check_series(s);
      auto it = std::find_if(legend.begin(), legend.end(),
                             [&](const LegendEntry& e) { return e.label == s.label; });
      if (it == legend.end()) {
        const std::string colour = !s.colour.empty() ? s.colour : palette[next_colour++ % palette.size()];
        legend.push_back({s.label, colour, !s.lower.empty()});
        colours[s.label] = colour;
      } else {
        it->band = it->band || !s.lower.empty();
      }
    }
    for (const auto& r : panel.references) {
      if (colours.count(r.label)) continue;
      const std::string colour = r.colour.empty() ? kReferenceColour : r.colour;
      LegendEntry e{r.label, colour, false, true};
      legend.push_back(e);
      colours[r.label] = colour;
    }
  }

  const double row_h = 1.7 * fs;
  const double swatch_w = 26.0;
  double legend_w = 0.0;
  for (const auto& e : legend) legend_w = std::max(legend_w, text_width(e.label, fs));
  if (!legend.empty()) legend_w += 12.0 + swatch_w + 8.0 + 12.0;
  const double legend_h = legend.empty() ? 0.0 : 8.0 + row_h * static_cast<double>(legend.size()) + 4.0;

  double header_h = kOuterMargin;
  if (!figure.title.empty()) header_h += fs + 7.0;
  if (!figure.subtitle.empty()) header_h += fs + 5.0;
  header_h += 10.0;  // the top tick label of an untitled panel must not touch the subtitle
  const auto n = static_cast<double>(figure.panels.size());
  const double panels_w = n * style.panel_width + (n - 1.0) * kPanelGap;
  const double width = kOuterMargin + panels_w + (legend.empty() ? 0.0 : 16.0 + legend_w) + kOuterMargin;
  const double height = header_h + std::max(style.panel_height, legend_h + 20.0) + kOuterMargin / 2.0;

  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\"" << num(height)
      << "\" viewBox=\"0 0 " << num(width) << ' ' << num(height)
      << "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"" << num(fs) << "\">\n";
  out << "<rect x=\"0\" y=\"0\" width=\"" << num(width) << "\" height=\"" << num(height) << "\" fill=\"white\"/>\n";
  double y = kOuterMargin;
  if (!figure.title.empty()) {
    y += fs + 3.0;
    out << "<text x=\"" << num(kOuterMargin) << "\" y=\"" << num(y) << "\" font-size=\"" << num(fs + 3.0)
        << "\" font-weight=\"bold\">" << xml_escape(figure.title) << "</text>\n";
    y += 4.0;
  }
  if (!figure.subtitle.empty()) {
    y += fs + 1.0;
    out << "<text x=\"" << num(kOuterMargin) << "\" y=\"" << num(y) << "\" fill=\"#555555\">"
        << xml_escape(figure.subtitle) << "</text>\n";
  }

  for (std::size_t i = 0; i < figure.panels.size(); ++i) {
    const double x0 = kOuterMargin + static_cast<double>(i) * (style.panel_width + kPanelGap);
    render_panel(out, figure.panels[i], static_cast<int>(i), x0, header_h, style, colours);
  }

  if (!legend.empty()) {
    // outside every plot area, level with the top of the first one, so it never covers data
    const double lx = kOuterMargin + panels_w + 16.0;
    const double ly = header_h + (figure.panels.front().title.empty() ? 10.0 : fs + 16.0);
    out << "<g class=\"legend\">\n";
    out << "<rect x=\"" << num(lx) << "\" y=\"" << num(ly) << "\" width=\"" << num(legend_w) << "\" height=\""
        << num(legend_h) << "\" fill=\"white\" stroke=\"#cccccc\" rx=\"3\"/>\n";
    for (std::size_t i = 0; i < legend.size(); ++i) {
      const auto& e = legend[i];
      const double cy = ly + 8.0 + row_h * (static_cast<double>(i) + 0.5);
      const double sx = lx + 12.0;
      if (e.band)
        out << "<rect x=\"" << num(sx) << "\" y=\"" << num(cy - 6.0) << "\" width=\"" << num(swatch_w)
            << "\" height=\"12\" fill=\"" << e.colour << "\" fill-opacity=\"" << kBandOpacity << "\"/>\n";
      out << "<line x1=\"" << num(sx) << "\" y1=\"" << num(cy) << "\" x2=\"" << num(sx + swatch_w) << "\" y2=\""
          << num(cy) << "\" stroke=\"" << e.colour << "\" stroke-width=\"" << kLineWidth + 0.5 << "\""
          << (e.dashed ? std::string(" stroke-dasharray=\"") + kReferenceDash + "\"" : std::string()) << "/>\n";
      out << "<text x=\"" << num(sx + swatch_w + 8.0) << "\" y=\"" << num(cy + 0.35 * fs) << "\">"
          << xml_escape(e.label) << "</text>\n";
    }
    out << "</g>\n";
  }
  out << "</svg>\n";
  return out.str();
}

std::string render_svg(const LineChart& chart, const ChartStyle& style) {
  Figure figure;
  figure.title = chart.title;
  figure.panels.push_back(chart);
  figure.panels.back().title.clear();
  return render_svg(figure, style);
}

}  // namespace spa
