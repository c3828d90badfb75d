// The RGB frame of one state, checked at hand-computed pixels. Default config: map 720 px,
// agent radius 4 px, d_detect 80 px; frames of 360 px, so 1 frame px = 2 world px.
#include <catch2/catch.hpp>

#include <array>
#include <string>

#include "spa/flocking/episode_raster.hpp"
#include "spa/flocking/flocking_env.hpp"

using spa::FlockingState;
using spa::RasterOptions;
using spa::RgbImage;

namespace {

using Colour = std::array<int, 3>;

Colour pixel(const RgbImage& image, int row, int col) {
  const std::uint8_t* p = image.at(row, col);
  return {p[0], p[1], p[2]};
}

Colour colour(const std::uint8_t (&c)[3]) { return {c[0], c[1], c[2]}; }

const Colour kWhite = colour(spa::kRasterBackground);
const Colour kBlack = colour(spa::kRasterObstacle);
const Colour kRed = colour(spa::kRasterTarget);
const Colour kGrey = colour(spa::kRasterRay);
const Colour kGreen = {0x2c, 0xa0, 0x2c};   // agent 0, "#2ca02c"
const Colour kPurple = {0x8e, 0x44, 0xad};  // agent 1, "#8e44ad"

spa::FlockingConfig two_agents() {
  spa::FlockingConfig c;
  c.num_agents = 2;
  c.num_obstacles = 2;  // one disc, one square
  return c;
}

// agent 0 at rest at (361, 361) with the target straight above it at (361, 701), so its middle
// ray points up; agent 1 at (101, 101); a disc of radius 40 at (601, 201), a square of half
// side 30 at (201, 601) (world px; centres off the frame's pixel edges)
FlockingState hand_state(const spa::FlockingModel& m) {
  FlockingState s;
  s.positions.resize(2, 2);
  s.positions << 361, 361,  101, 101;
  s.velocities.setZero(2, 2);
  s.target = {361, 701};
  s.disc_centres.resize(1, 2);
  s.disc_centres << 601, 201;
  s.disc_radii.setConstant(1, 40);
  s.square_centres.resize(1, 2);
  s.square_centres << 201, 601;
  s.square_half_sides.setConstant(1, 30);
  spa::update_previous_distances(m, s);
  return s;
}

RasterOptions half_size() {
  RasterOptions o;
  o.size_px = 360;
  return o;
}

}  // namespace

TEST_CASE("the frame is size_px square, row-major RGB", "[raster]") {
  const spa::FlockingEnv env(two_agents());
  const RgbImage image = spa::rasterize(env.model(), hand_state(env.model()), half_size());
  CHECK(image.width == 360);
  CHECK(image.height == 360);
  CHECK(image.pixels.size() == 360u * 360u * 3u);
  const RgbImage full = spa::rasterize(env.model(), hand_state(env.model()));
  CHECK(full.width == 512);
  CHECK(full.pixels.size() == 512u * 512u * 3u);
}

TEST_CASE("target, agents, obstacles and background at hand-computed pixels", "[raster]") {
  const spa::FlockingEnv env(two_agents());
  const RgbImage image = spa::rasterize(env.model(), hand_state(env.model()), half_size());
  // frame (col, row) = (x / 2, (720 - y) / 2)
  CHECK(pixel(image, 9, 180) == kRed);       // target (361, 701) -> (180.5, 9.5)
  CHECK(pixel(image, 179, 180) == kGreen);   // agent 0 (361, 361) -> (180.5, 179.5)
  CHECK(pixel(image, 309, 50) == kPurple);   // agent 1 (101, 101) -> (50.5, 309.5)
  CHECK(pixel(image, 259, 300) == kBlack);   // disc (601, 201) -> (300.5, 259.5), r 20
  CHECK(pixel(image, 259, 319) == kBlack);   // 19 px right of the disc's centre: inside
  CHECK(pixel(image, 259, 322) == kWhite);   // 22 px right: outside
  CHECK(pixel(image, 59, 100) == kBlack);    // square (201, 601) -> (100.5, 59.5), half 15
  CHECK(pixel(image, 59 + 14, 100 - 14) == kBlack);  // near its corner
  CHECK(pixel(image, 59 + 16, 100) == kWhite);        // just below it
  CHECK(pixel(image, 350, 350) == kWhite);
  CHECK(pixel(image, 0, 0) == kWhite);
}

TEST_CASE("the target and small agents are enlarged to the options' sizes", "[raster]") {
  const spa::FlockingEnv env(two_agents());
  // the target is 3 px wide in the world, 1.5 frame px: drawn 8 frame px wide
  const RgbImage image = spa::rasterize(env.model(), hand_state(env.model()), half_size());
  CHECK(pixel(image, 9, 180 + 3) == kRed);
  CHECK(pixel(image, 9, 180 + 5) == kWhite);
  // agent 1 (4 px, 2 frame px) is drawn with radius 3: the pixel 3 px below its centre is in,
  // 4 px below is not (no ray points down: they fan out around the heading, up and right)
  CHECK(pixel(image, 309 + 3, 50) == kPurple);
  CHECK(pixel(image, 309 + 4, 50) == kWhite);
  RasterOptions tiny = half_size();
  tiny.min_agent_radius_px = 0.0;
  tiny.target_marker_px = 0.0;
  const RgbImage small = spa::rasterize(env.model(), hand_state(env.model()), tiny);
  CHECK(pixel(small, 309 + 3, 50) == kWhite);   // radius 2 now: 3 px away is outside
  CHECK(pixel(small, 309 + 2, 50) == kPurple);  // 2 px away: on the closed disc
  CHECK(pixel(small, 9, 180 + 3) == kWhite);   // the target is 1.5 px wide now
}

TEST_CASE("rays end where the reading does", "[raster]") {
  const spa::FlockingEnv env(two_agents());
  const RgbImage image = spa::rasterize(env.model(), hand_state(env.model()), half_size());
  // agent 0's middle ray points up and sees nothing: it ends 80 + 4 px above the centre, at
  // y = 445 (frame row 137.5); drawn from row 179.5 up
  CHECK(pixel(image, 160, 180) == kGrey);
  CHECK(pixel(image, 138, 180) == kGrey);
  CHECK(pixel(image, 134, 180) == kWhite);
  RasterOptions no_rays = half_size();
  no_rays.rays = false;
  CHECK(pixel(spa::rasterize(env.model(), hand_state(env.model()), no_rays), 160, 180) == kWhite);
}

TEST_CASE("an agent past a wall is clipped, not an error", "[raster]") {
  const spa::FlockingEnv env(two_agents());
  FlockingState s = hand_state(env.model());
  s.positions.row(1) << -2, 101;
  const RgbImage image = spa::rasterize(env.model(), s, half_size());
  CHECK(pixel(image, 309, 0) == kPurple);
}

TEST_CASE("bad options and states are refused naming the field", "[raster]") {
  const spa::FlockingEnv env(two_agents());
  const FlockingState s = hand_state(env.model());
  RasterOptions o;
  o.size_px = 0;
  CHECK_THROWS_WITH(spa::rasterize(env.model(), s, o), Catch::Contains("size_px = 0"));
  o = RasterOptions{};
  o.min_agent_radius_px = -1.0;
  CHECK_THROWS_WITH(spa::rasterize(env.model(), s, o), Catch::Contains("min_agent_radius_px"));
  o = RasterOptions{};
  o.agent_colours = {"#12345g"};
  CHECK_THROWS_WITH(spa::rasterize(env.model(), s, o), Catch::Contains("'#12345g'"));
  o.agent_colours = {};
  CHECK_THROWS_WITH(spa::rasterize(env.model(), s, o), Catch::Contains("agent_colours"));
  FlockingState wrong = s;
  wrong.positions.resize(3, 2);
  CHECK_THROWS_WITH(spa::rasterize(env.model(), wrong, RasterOptions{}),
                    Catch::Contains("positions"));
}
