#include "spa/flocking/episode_raster.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "spa/flocking/flocking_env.hpp"

namespace spa {

namespace {

struct Rgb {
  std::uint8_t c[3];
};

Rgb rgb(const std::uint8_t (&c)[3]) { return Rgb{{c[0], c[1], c[2]}}; }

// "#rrggbb" -> bytes
Rgb parse_colour(const std::string& text) {
  auto hex = [&](char ch) -> int {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
  };
  bool ok = text.size() == 7 && text[0] == '#';
  Rgb out{};
  for (int k = 0; ok && k < 3; ++k) {
    const int hi = hex(text[1 + 2 * k]), lo = hex(text[2 + 2 * k]);
    ok = hi >= 0 && lo >= 0;
    out.c[k] = static_cast<std::uint8_t>(16 * hi + lo);
  }
  if (!ok)
    throw std::invalid_argument("invalid RasterOptions.agent_colours entry '" + text +
                                "': expected #rrggbb");
  return out;
}

void check_options(const RasterOptions& o) {
  if (o.size_px < 1 || o.size_px > 16384)
    throw std::invalid_argument("invalid RasterOptions.size_px = " + std::to_string(o.size_px) +
                                ": expected 1 .. 16384");
  if (!(o.min_agent_radius_px >= 0.0) || !std::isfinite(o.min_agent_radius_px))
    throw std::invalid_argument("invalid RasterOptions.min_agent_radius_px = " +
                                std::to_string(o.min_agent_radius_px) + ": expected a finite number >= 0");
  if (!(o.target_marker_px >= 0.0) || !std::isfinite(o.target_marker_px))
    throw std::invalid_argument("invalid RasterOptions.target_marker_px = " +
                                std::to_string(o.target_marker_px) + ": expected a finite number >= 0");
  if (o.agent_colours.empty())
    throw std::invalid_argument("invalid RasterOptions.agent_colours: expected at least one colour");
}

// the frame, in frame px: x to the right, y down, pixel (row, col) covering [col, col + 1) x
// [row, row + 1)
class Canvas {
 public:
  explicit Canvas(int size) {
    image_.width = image_.height = size;
    image_.pixels.resize(static_cast<std::size_t>(size) * size * 3);
    for (std::size_t k = 0; k < image_.pixels.size(); k += 3)
      std::copy(kRasterBackground, kRasterBackground + 3, image_.pixels.begin() + k);
  }

  // every pixel whose centre lies in the closed disc
  void disc(double cx, double cy, double r, Rgb colour) {
    const int r0 = first(cy - r), r1 = last(cy + r), c0 = first(cx - r), c1 = last(cx + r);
    for (int row = r0; row <= r1; ++row)
      for (int col = c0; col <= c1; ++col) {
        const double dx = col + 0.5 - cx, dy = row + 0.5 - cy;
        if (dx * dx + dy * dy <= r * r) set(row, col, colour);
      }
  }

  // every pixel whose centre lies in the closed axis-aligned square
  void square(double cx, double cy, double half, Rgb colour) {
    for (int row = first(cy - half); row <= last(cy + half); ++row)
      for (int col = first(cx - half); col <= last(cx + half); ++col) set(row, col, colour);
  }

  // the pixels under a segment, sampled every half pixel
  void line(double x0, double y0, double x1, double y1, Rgb colour) {
    const int samples = 1 + static_cast<int>(std::ceil(2.0 * std::hypot(x1 - x0, y1 - y0)));
    for (int k = 0; k <= samples; ++k) {
      const double f = static_cast<double>(k) / samples;
      const double x = x0 + f * (x1 - x0), y = y0 + f * (y1 - y0);
      if (x >= 0.0 && y >= 0.0 && x < image_.width && y < image_.height)
        set(static_cast<int>(y), static_cast<int>(x), colour);
    }
  }

  RgbImage take() { return std::move(image_); }

 private:
  // the first and last pixel index whose centre can be >= lo, <= hi, clipped to the frame
  // (clamped as doubles first: a shape far outside the frame must not overflow the cast)
  int first(double lo) const {
    return static_cast<int>(std::clamp(std::ceil(lo - 0.5), 0.0, double(image_.width)));
  }
  int last(double hi) const {
    return static_cast<int>(std::clamp(std::floor(hi - 0.5), -1.0, double(image_.width - 1)));
  }
  void set(int row, int col, Rgb colour) {
    std::uint8_t* p = image_.pixels.data() + (static_cast<std::size_t>(row) * image_.width + col) * 3;
    std::copy(colour.c, colour.c + 3, p);
  }

  RgbImage image_;
};

}  // namespace

RgbImage rasterize(const FlockingModel& m, const FlockingState& s, const RasterOptions& o) {
  check_options(o);
  check_state_shapes(m, s);
  std::vector<Rgb> agent_colours;
  for (const auto& text : o.agent_colours) agent_colours.push_back(parse_colour(text));

  // world px, y up -> frame px, y down
  const double scale = o.size_px / m.map;
  auto fx = [&](double x) { return x * scale; };
  auto fy = [&](double y) { return (m.map - y) * scale; };
  Canvas canvas(o.size_px);

  for (Eigen::Index k = 0; k < s.disc_radii.size(); ++k)
    canvas.disc(fx(s.disc_centres(k, 0)), fy(s.disc_centres(k, 1)), s.disc_radii[k] * scale,
                rgb(kRasterObstacle));
  for (Eigen::Index k = 0; k < s.square_half_sides.size(); ++k)
    canvas.square(fx(s.square_centres(k, 0)), fy(s.square_centres(k, 1)),
                  s.square_half_sides[k] * scale, rgb(kRasterObstacle));

  // the target is smaller than a pixel at most sizes: enlarged, as in the paper
  const double target_half = 0.5 * std::max(o.target_marker_px, 2.0 * m.target_half * scale);
  canvas.square(fx(s.target.x()), fy(s.target.y()), target_half, rgb(kRasterTarget));

  // rays from each centre to where its reading ends: reading * d_detect past the body's surface
  if (o.rays) {
    std::vector<double> row(static_cast<std::size_t>(m.obs_dim));
    for (int i = 0; i < m.num_agents; ++i) {
      observe_agent(m, s, i, row.data());
      const Eigen::Vector2d h = heading(m, s, i);
      const double x = s.positions(i, 0), y = s.positions(i, 1);
      for (int k = 0; k < m.num_rays; ++k) {
        const double length = row[static_cast<std::size_t>(m.obs_rays + k)] * m.detect_range +
                              m.agent_radius;
        const double dx = h.x() * m.ray_cos[k] - h.y() * m.ray_sin[k];
        const double dy = h.x() * m.ray_sin[k] + h.y() * m.ray_cos[k];
        canvas.line(fx(x), fy(y), fx(x + length * dx), fy(y + length * dy), rgb(kRasterRay));
      }
    }
  }

  const double agent_radius = std::max(o.min_agent_radius_px, m.agent_radius * scale);
  for (int i = 0; i < m.num_agents; ++i)
    canvas.disc(fx(s.positions(i, 0)), fy(s.positions(i, 1)), agent_radius,
                agent_colours[static_cast<std::size_t>(i) % agent_colours.size()]);
  return canvas.take();
}

}  // namespace spa
