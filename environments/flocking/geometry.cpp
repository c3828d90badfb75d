#include "spa/flocking/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace spa::geometry {

double ray_disc(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                const Eigen::Vector2d& centre, double radius) {
  // |origin + t dir - centre|^2 = r^2  ->  t^2 + 2 b t + c = 0 with |dir| = 1
  const Eigen::Vector2d f = origin - centre;
  const double c = f.squaredNorm() - radius * radius;
  if (c <= 0.0) return 0.0;
  const double b = f.dot(dir);
  if (b >= 0.0) return kNoHit;  // outside and heading away
  const double disc = b * b - c;
  if (disc < 0.0) return kNoHit;
  return -b - std::sqrt(disc);
}

double ray_square(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                  const Eigen::Vector2d& centre, double half_side) {
  const Eigen::Vector2d rel = origin - centre;
  if (std::abs(rel.x()) <= half_side && std::abs(rel.y()) <= half_side) return 0.0;
  // slab method: the ray is inside the square for t in [t_near, t_far]
  double t_near = -kNoHit;
  double t_far = kNoHit;
  for (int a = 0; a < 2; ++a) {
    if (dir[a] == 0.0) {
      if (std::abs(rel[a]) > half_side) return kNoHit;
      continue;
    }
    const double inv = 1.0 / dir[a];
    double t0 = (-half_side - rel[a]) * inv;
    double t1 = (half_side - rel[a]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far || t_far < 0.0) return kNoHit;
  return t_near;
}

double ray_walls(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double map_size) {
  double t = kNoHit;
  for (int a = 0; a < 2; ++a) {
    if (!(origin[a] > 0.0 && origin[a] < map_size)) return 0.0;
    if (dir[a] > 0.0) t = std::min(t, (map_size - origin[a]) / dir[a]);
    else if (dir[a] < 0.0) t = std::min(t, -origin[a] / dir[a]);
  }
  return t;
}

double point_square_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& centre,
                             double half_side) {
  const double dx = std::max(std::abs(p.x() - centre.x()) - half_side, 0.0);
  const double dy = std::max(std::abs(p.y() - centre.y()) - half_side, 0.0);
  return std::hypot(dx, dy);
}

double point_wall_distance(const Eigen::Vector2d& p, double map_size) {
  return std::min({p.x(), p.y(), map_size - p.x(), map_size - p.y()});
}

bool discs_overlap(const Eigen::Vector2d& c1, double r1, const Eigen::Vector2d& c2, double r2) {
  const double r = r1 + r2;
  return (c1 - c2).squaredNorm() < r * r;
}

bool disc_square_overlap(const Eigen::Vector2d& c, double r, const Eigen::Vector2d& square_centre,
                         double half_side) {
  const double dx = std::max(std::abs(c.x() - square_centre.x()) - half_side, 0.0);
  const double dy = std::max(std::abs(c.y() - square_centre.y()) - half_side, 0.0);
  return dx * dx + dy * dy < r * r;
}

bool squares_overlap(const Eigen::Vector2d& c1, double h1, const Eigen::Vector2d& c2, double h2) {
  const double h = h1 + h2;
  return std::abs(c1.x() - c2.x()) < h && std::abs(c1.y() - c2.y()) < h;
}

bool disc_inside_map(const Eigen::Vector2d& c, double r, double map_size) {
  return c.x() - r >= 0.0 && c.y() - r >= 0.0 && c.x() + r <= map_size && c.y() + r <= map_size;
}

bool square_inside_map(const Eigen::Vector2d& c, double half_side, double map_size) {
  return disc_inside_map(c, half_side, map_size);
}

}  // namespace spa::geometry
