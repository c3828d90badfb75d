#pragma once
// One state of the flocking task drawn as an RGB frame (what render_mode "rgb_array" returns in
// Python): the white map filling the frame, black obstacles, the red (enlarged) target, each
// agent's rangefinder rays up to its reading in grey, and one coloured disc per agent. Plain
// pixels, no dependency; episode_render.hpp draws whole episodes as SVG instead.

#include <cstdint>
#include <string>
#include <vector>

#include "spa/flocking/episode_render.hpp"
#include "spa/flocking/flocking_state.hpp"

namespace spa {

/// An 8-bit RGB image: pixels[(row * width + col) * 3 + channel], row 0 at the top.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< [height, width, 3]

  const std::uint8_t* at(int row, int col) const {
    return pixels.data() + (static_cast<std::size_t>(row) * width + col) * 3;
  }
};

struct RasterOptions {
  int size_px = 512;                 ///< side of the square frame, which the map fills, frame px
  double min_agent_radius_px = 3.0;  ///< agents are drawn at least this large, frame px
  double target_marker_px = 8.0;     ///< drawn side of the target at least (enlarged, as the SVG's), frame px
  bool rays = true;                  ///< each agent's rangefinder rays, from its centre to its reading
  /// Agent colours as "#rrggbb" by agent index, cycled (the SVG's trajectory colours).
  std::vector<std::string> agent_colours = RenderOptions{}.agent_colours;
};

/// Colours of what rasterize draws besides the agents.
inline constexpr std::uint8_t kRasterBackground[3] = {255, 255, 255};
inline constexpr std::uint8_t kRasterObstacle[3] = {0, 0, 0};
inline constexpr std::uint8_t kRasterTarget[3] = {255, 0, 0};
inline constexpr std::uint8_t kRasterRay[3] = {170, 170, 170};

/// Draws `state` with the map [0, map]^2 px (y up) filling a size_px square frame (row 0 at the
/// top). A pixel belongs to a shape when its centre does; agents past a wall are clipped.
/// Throws std::invalid_argument on options out of range (naming the field and the value) and on
/// a state whose shapes do not match the model.
RgbImage rasterize(const FlockingModel& model, const FlockingState& state,
                   const RasterOptions& options = RasterOptions{});

}  // namespace spa
