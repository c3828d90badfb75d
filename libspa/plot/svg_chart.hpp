#pragma once
// Line charts written as SVG text, with no dependency: enough for the convergence curves of the
// paper's Fig. 6 and 7 (success rate on a fifth-root axis, reward on a symmetric-log axis, a mean
// line per algorithm and a shaded band for the spread over seeds), several panels side by side.

#include <optional>
#include <string>
#include <vector>

namespace spa {

/// How a data value maps to the y axis before the axis is scaled to pixels.
enum class AxisScale {
  kLinear,     ///< t = y
  kFifthRoot,  ///< t = sign(y) |y|^(1/5): spreads out values near 0 (success rates, Fig. 6)
  kSymlog,     ///< t = sign(y) log10(1 + |y| / linthresh): logarithmic far from 0, linear near it
};

/// The y axis transform: a scale and, for symlog, where it turns from linear to logarithmic.
struct AxisTransform {
  AxisScale scale = AxisScale::kLinear;
  double linthresh = 1.0;  ///< symlog only, data units (> 0): |y| << linthresh is near-linear

  double forward(double y) const;  ///< data value -> transformed value
  double inverse(double t) const;  ///< transformed value -> data value
};

/// sign(y) |y|^(1/5); fifth_root(0.03125) = 0.5 (0.5^5 = 1/32).
double fifth_root(double y);
/// sign(y) log10(1 + |y| / linthresh); symlog(99, 1) = 2, symlog(-9, 1) = -1.
double symlog(double y, double linthresh);
/// The inverse of symlog(): sign(t) linthresh (10^|t| - 1).
double symlog_inverse(double t, double linthresh);

/// A tick: where it sits (a data value, untransformed) and the text under or beside it.
struct Tick {
  double value = 0.0;
  std::string label;
};

/// An axis: the data range it spans (widened outward to tick values) and its ticks.
struct AxisRange {
  double lo = 0.0;
  double hi = 1.0;
  std::vector<Tick> ticks;  ///< ascending, all within [lo, hi]
};

/// Builds an axis covering [data_lo, data_hi]. Linear: about `target_ticks` ticks at steps of
/// 1, 2, 2.5 or 5 x 10^k. Fifth root: 0, 0.001, 0.01, 0.05, 0.1, 0.25, 0.5, 1 (and their decade
/// multiples and negatives). Symlog: 0, ±1, ±10, ±100 ... x linthresh, with 2 and 5 x 10^k
/// added when fewer than four decades fall in range. Non-linear ticks closer than 6 % of the
/// axis to a more important one (0, then decades) are dropped so that labels never overlap.
AxisRange make_axis(const AxisTransform& transform, double data_lo, double data_hi,
                    int target_ticks = 6);

/// Short tick text: "0", "0.05", "250", "-10", "15k", "12.5k", "2M"; at most 4 significant digits.
/// An axis passes its largest |value| so that all its ticks share a suffix ("2.5k" beside "10k").
std::string format_tick(double value, double axis_max_abs = 0.0);

/// One line of a chart: the mean over seeds, and optionally the band of their spread.
struct Series {
  std::string label;          ///< legend text; series with equal labels share a colour
  std::string colour;         ///< CSS colour; empty: the next colour of the palette
  std::vector<double> x;      ///< [n]
  std::vector<double> y;      ///< [n], the line; non-finite values break it
  std::vector<double> lower;  ///< [n] or empty: lower edge of the shaded band
  std::vector<double> upper;  ///< [n] or empty: upper edge of the shaded band
};

/// A horizontal dashed line across a panel at a fixed value: a reference the series are read
/// against (the APF controller's success rate beside the learners' curves).
struct ReferenceLine {
  std::string label;   ///< legend text; lines with equal labels share a colour and an entry
  double y = 0.0;      ///< data value; a non-finite one is not drawn
  std::string colour;  ///< CSS colour; empty: dark grey
};

/// One panel: axes, grid, series. The legend is drawn by the figure, outside the plot areas.
struct LineChart {
  std::string title;                   ///< above the plot area; may be empty
  std::string x_label;
  std::string y_label;
  AxisTransform y_axis;
  std::optional<double> y_min;         ///< empty: from the data (bands included)
  std::optional<double> y_max;         ///< empty: from the data (bands included)
  std::vector<Series> series;
  std::vector<ReferenceLine> references;  ///< drawn over the series; their values widen the y range
};

/// Several panels side by side with one title, one subtitle and one shared legend.
struct Figure {
  std::string title;
  std::string subtitle;  ///< e.g. what the line and the band are; may be empty
  std::vector<LineChart> panels;
};

/// Sizes in pixels.
struct ChartStyle {
  double panel_width = 480.0;   ///< one panel, axis labels included
  double panel_height = 360.0;  ///< one panel, axis labels included
  double font_size = 13.0;      ///< ticks, axis labels and legend; titles are larger
};

/// Colour-blind-safe palette (Okabe & Ito), in the order series receive colours.
const std::vector<std::string>& chart_palette();

/// The figure as a standalone SVG document (starts with "<svg"). Throws std::invalid_argument if
/// a series' y, lower or upper does not match its x in length.
std::string render_svg(const Figure& figure, const ChartStyle& style = {});

/// A single chart: a figure of one panel whose title is the chart's title.
std::string render_svg(const LineChart& chart, const ChartStyle& style = {});

}  // namespace spa
