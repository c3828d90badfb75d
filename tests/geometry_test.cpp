// Ray casts and overlap tests against answers worked out by hand.
#include <catch2/catch.hpp>

#include <cmath>

#include "spa/flocking/geometry.hpp"

using Eigen::Vector2d;
namespace geo = spa::geometry;

TEST_CASE("ray_disc: hits, misses, origin inside", "[geometry]") {
  const Vector2d o(0, 0);
  const Vector2d east(1, 0);
  // centre 10 ahead, radius 3: the near side is at x = 7
  CHECK(geo::ray_disc(o, east, {10, 0}, 3) == Approx(7));
  // centre off the ray by 4, radius 5: (x - 10)^2 + 16 = 25 -> x = 7
  CHECK(geo::ray_disc(o, east, {10, 4}, 5) == Approx(7));
  // tangent: centre (10, 3), radius 3 touches the ray at x = 10
  CHECK(geo::ray_disc(o, east, {10, 3}, 3) == Approx(10));
  // diagonal ray at a disc on the diagonal: 10 sqrt 2 - 2
  const Vector2d ne(std::sqrt(0.5), std::sqrt(0.5));
  CHECK(geo::ray_disc(o, ne, {10, 10}, 2) == Approx(10 * std::sqrt(2.0) - 2));
  // beside the ray, behind the origin, and passing just clear
  CHECK(geo::ray_disc(o, {0, 1}, {10, 0}, 3) == geo::kNoHit);
  CHECK(geo::ray_disc(o, east, {-10, 0}, 3) == geo::kNoHit);
  CHECK(geo::ray_disc(o, east, {10, 3.001}, 3) == geo::kNoHit);
  // origin inside or on the circle reads 0
  CHECK(geo::ray_disc(o, east, {1, 0}, 3) == 0.0);
  CHECK(geo::ray_disc(o, east, {-3, 0}, 3) == 0.0);
}

TEST_CASE("ray_square: faces, corners, misses, origin inside", "[geometry]") {
  const Vector2d o(0, 0);
  const Vector2d east(1, 0);
  // square [8, 12] x [-2, 2]: the west face at x = 8
  CHECK(geo::ray_square(o, east, {10, 0}, 2) == Approx(8));
  // square [8, 12] x [-0.5, 3.5] still spans y = 0
  CHECK(geo::ray_square(o, east, {10, 1.5}, 2) == Approx(8));
  // square [8, 12] x [1, 5] lies above the ray
  CHECK(geo::ray_square(o, east, {10, 3}, 2) == geo::kNoHit);
  // diagonal ray reaches the corner (8, 8) of [8, 12]^2 at 8 sqrt 2
  const Vector2d ne(std::sqrt(0.5), std::sqrt(0.5));
  CHECK(geo::ray_square(o, ne, {10, 10}, 2) == Approx(8 * std::sqrt(2.0)));
  // straight down from (10, 10) onto [7, 13] x [-3, 3]: the top face y = 3 at 7
  CHECK(geo::ray_square({10, 10}, {0, -1}, {10, 0}, 3) == Approx(7));
  // a slanted ray (0.6, 0.8) from (0, 0) into [5, 9] x [9, 13]: y = 9 at t = 11.25, x = 6.75
  CHECK(geo::ray_square(o, {0.6, 0.8}, {7, 11}, 2) == Approx(11.25));
  // behind and inside
  CHECK(geo::ray_square(o, east, {-10, 0}, 2) == geo::kNoHit);
  CHECK(geo::ray_square(o, east, {1, 1}, 2) == 0.0);
  CHECK(geo::ray_square(o, east, {2, 0}, 2) == 0.0);  // on the face
}

TEST_CASE("ray_walls: from inside the map, and from outside", "[geometry]") {
  const double map = 100;
  const Vector2d o(20, 30);
  CHECK(geo::ray_walls(o, {1, 0}, map) == Approx(80));
  CHECK(geo::ray_walls(o, {-1, 0}, map) == Approx(20));
  CHECK(geo::ray_walls(o, {0, 1}, map) == Approx(70));
  CHECK(geo::ray_walls(o, {0, -1}, map) == Approx(30));
  // (0.6, 0.8): the east wall at 80 / 0.6 = 133.3, the north wall at 70 / 0.8 = 87.5 first
  CHECK(geo::ray_walls(o, {0.6, 0.8}, map) == Approx(87.5));
  // (-0.8, -0.6): west at 20 / 0.8 = 25, south at 30 / 0.6 = 50
  CHECK(geo::ray_walls(o, {-0.8, -0.6}, map) == Approx(25));
  CHECK(geo::ray_walls({-1, 50}, {1, 0}, map) == 0.0);
  CHECK(geo::ray_walls({50, 100}, {0, -1}, map) == 0.0);
}

TEST_CASE("point distances", "[geometry]") {
  // (13, 14) to [9, 11]^2: dx = 2, dy = 3
  CHECK(geo::point_square_distance({13, 14}, {10, 10}, 1) == Approx(std::sqrt(13.0)));
  CHECK(geo::point_square_distance({10.5, 9.5}, {10, 10}, 1) == 0.0);
  CHECK(geo::point_square_distance({10, 14}, {10, 10}, 1) == Approx(3));
  CHECK(geo::point_wall_distance({20, 30}, 100) == Approx(20));
  CHECK(geo::point_wall_distance({20, 97}, 100) == Approx(3));
  CHECK(geo::point_wall_distance({-2, 50}, 100) == Approx(-2));
}

TEST_CASE("overlap tests are strict", "[geometry]") {
  CHECK_FALSE(geo::discs_overlap({0, 0}, 1, {2, 0}, 1));  // touching
  CHECK(geo::discs_overlap({0, 0}, 1, {1.9, 0}, 1));
  CHECK(geo::discs_overlap({0, 0}, 1, {0.5, 0}, 0.1));  // one inside the other

  CHECK_FALSE(geo::disc_square_overlap({0, 0}, 1, {2, 0}, 1));  // touching a face
  CHECK(geo::disc_square_overlap({0, 0}, 1, {1.9, 0}, 1));
  // corner (0.7, 0.7) is 0.99 from the centre; corner (0.8, 0.8) is 1.13
  CHECK(geo::disc_square_overlap({0, 0}, 1, {1.7, 1.7}, 1));
  CHECK_FALSE(geo::disc_square_overlap({0, 0}, 1, {1.8, 1.8}, 1));
  CHECK(geo::disc_square_overlap({0, 0}, 0.1, {0, 0}, 1));  // disc inside the square

  CHECK_FALSE(geo::squares_overlap({0, 0}, 1, {2, 0}, 1));
  CHECK(geo::squares_overlap({0, 0}, 1, {1.9, 0.5}, 1));
  CHECK_FALSE(geo::squares_overlap({0, 0}, 1, {1.9, 2.1}, 1));
}

TEST_CASE("inside-map tests are closed", "[geometry]") {
  CHECK(geo::disc_inside_map({5, 5}, 5, 100));
  CHECK(geo::disc_inside_map({95, 95}, 5, 100));
  CHECK_FALSE(geo::disc_inside_map({4.9, 5}, 5, 100));
  CHECK_FALSE(geo::disc_inside_map({50, 95.1}, 5, 100));
  CHECK(geo::square_inside_map({2, 98}, 2, 100));
  CHECK_FALSE(geo::square_inside_map({2, 98.5}, 2, 100));
}
