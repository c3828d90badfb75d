#pragma once
// Pure 2-d geometry of the flocking map: ray casts and overlap tests between discs, axis-aligned
// squares and the map's walls. Any consistent length unit (the env uses px). The map is the square
// [0, map_size]^2. Ray directions must be unit vectors.

#include <Eigen/Core>

#include <limits>

namespace spa::geometry {

/// What a ray cast returns when it hits nothing.
inline constexpr double kNoHit = std::numeric_limits<double>::infinity();

/// Distance along the ray to the circle of the disc; 0 when the origin lies in the closed disc;
/// kNoHit when the ray misses it or the disc lies behind the origin.
double ray_disc(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                const Eigen::Vector2d& centre, double radius);

/// Distance along the ray to the boundary of the axis-aligned square with the given half side;
/// 0 when the origin lies in the closed square; kNoHit on a miss.
double ray_square(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                  const Eigen::Vector2d& centre, double half_side);

/// Distance along the ray from a point inside the map to the first wall; 0 when the origin is not
/// strictly inside the map (a wall "contains" everything outside it).
double ray_walls(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double map_size);

/// Euclidean distance from a point to the closed axis-aligned square (0 inside it).
double point_square_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& centre,
                             double half_side);

/// Distance from a point to the nearest wall when inside the map (negative outside).
double point_wall_distance(const Eigen::Vector2d& p, double map_size);

/// Overlap tests are strict: shapes that only touch do not overlap.
bool discs_overlap(const Eigen::Vector2d& c1, double r1, const Eigen::Vector2d& c2, double r2);
bool disc_square_overlap(const Eigen::Vector2d& c, double r, const Eigen::Vector2d& square_centre,
                         double half_side);
bool squares_overlap(const Eigen::Vector2d& c1, double h1, const Eigen::Vector2d& c2, double h2);

/// Whether the closed disc lies in the closed map (touching a wall is inside).
bool disc_inside_map(const Eigen::Vector2d& c, double r, double map_size);
/// Whether the closed square lies in the closed map.
bool square_inside_map(const Eigen::Vector2d& c, double half_side, double map_size);

}  // namespace spa::geometry
