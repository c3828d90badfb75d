#include "spa/flocking/flocking_layout.hpp"

#include <algorithm>
#include <cmath>

namespace spa {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double wrap_unit_angle(double u) { return u - 2.0 * std::floor((u + 1.0) * 0.5); }

void action_to_force(ActionMode mode, const double* u, double max_force, double& fx, double& fy,
                     double& force) {
  const double u0 = std::clamp(u[0], -1.0, 1.0);
  if (mode == ActionMode::kPolar || mode == ActionMode::kPolarAbs) {
    const double phi = wrap_unit_angle(u[1]) * kPi;
    force = (mode == ActionMode::kPolar ? 0.5 * (u0 + 1.0) : std::abs(u0)) * max_force;
    fx = force * std::cos(phi);
    fy = force * std::sin(phi);
  } else if (mode == ActionMode::kPolarVector) {
    // the direction's length carries nothing: only its angle (no wrap for a tanh to cross)
    const double phi = std::atan2(u[2], u[1]);
    force = std::abs(u0) * max_force;
    fx = force * std::cos(phi);
    fy = force * std::sin(phi);
  } else {
    // the box's corners reach sqrt(2) F_max: scale back onto the disc
    const double u1 = std::clamp(u[1], -1.0, 1.0);
    const double norm = std::sqrt(u0 * u0 + u1 * u1);
    const double scale = norm > 1.0 ? max_force / norm : max_force;
    fx = u0 * scale;
    fy = u1 * scale;
    force = std::sqrt(fx * fx + fy * fy);
  }
}

FlockingLayout::FlockingLayout(const FlockingConfig& env)
    : num_others_(env.neighbours > 0 ? env.neighbours : env.num_agents - 1),
      other_stride_(env.neighbours > 0 ? 5 : 2),
      num_rays_(env.num_rays),
      rays_(2 + other_stride_ * num_others_),
      velocity_(rays_ + env.num_rays),
      action_dim_(env.action_dim()),
      action_mode_(env.action_mode),
      max_force_(env.agent_mass * env.max_accel),
      speed_scale_px_(env.max_speed * env.unit_px),
      heading_min_speed_px_(env.heading_min_speed_px) {}

std::vector<Slice> FlockingLayout::observation_slices() const {
  return {{"target", target(), 2},
          // under env.neighbours a set of k records, each ending in its presence flag
          {"others", others(), other_stride_ * num_others_, other_stride_ == 5 ? num_others_ : 0},
          {"rays", rays_, num_rays_},
          {"velocity", velocity_, 2}};
}

std::vector<Slice> FlockingLayout::action_slices() const {
  switch (action_mode_) {
    case ActionMode::kCartesian: return {{"force", 0, 2}};
    case ActionMode::kPolarVector: return {{"thrust", 0, 1}, {"direction", 1, 2}};
    case ActionMode::kPolar:
    case ActionMode::kPolarAbs: break;
  }
  return {{"thrust", 0, 1}, {"angle", 1, 1}};
}

Eigen::Vector2d FlockingLayout::heading(const double* obs) const {
  // same rule as the env (SPEC 3), so the ray directions are those the env cast
  const double vx = obs[velocity_] * speed_scale_px_;
  const double vy = obs[velocity_ + 1] * speed_scale_px_;
  const double speed = std::sqrt(vx * vx + vy * vy);  // bounded inputs: hypot is not needed
  // speed > 0 too: heading_min_speed_px may be 0, and a zero velocity has no direction
  if (speed >= heading_min_speed_px_ && speed > 0.0) return {vx / speed, vy / speed};
  const double tx = obs[target()];
  const double ty = obs[target() + 1];
  const double d = std::sqrt(tx * tx + ty * ty);
  // on the target with no velocity there is no direction at all: take +x (angle 0)
  if (d > 0.0) return {tx / d, ty / d};
  return {1.0, 0.0};
}

void FlockingLayout::force_to_action(const Eigen::Vector2d& force, double magnitude,
                                     double* action) const {
  const double norm = force.norm();
  if (!(norm > 0.0)) {
    // no force: zero thrust, angle 0 by convention (cartesian, polar_vector: the origin)
    action[0] = action_mode_ == ActionMode::kPolar ? -1.0 : 0.0;
    action[1] = 0.0;
    if (action_mode_ == ActionMode::kPolarVector) action[2] = 0.0;
    return;
  }
  if (action_mode_ == ActionMode::kCartesian) {
    // the same force as (F_x, F_y) / F_max
    action[0] = magnitude / max_force_ * force.x() / norm;
    action[1] = magnitude / max_force_ * force.y() / norm;
    return;
  }
  if (action_mode_ == ActionMode::kPolarVector) {
    action[0] = magnitude / max_force_;
    action[1] = force.x() / norm;
    action[2] = force.y() / norm;
    return;
  }
  action[0] = action_mode_ == ActionMode::kPolar ? 2.0 * magnitude / max_force_ - 1.0
                                                 : magnitude / max_force_;
  // atan2 is in [-pi, pi]; the box is [-1, 1), so +pi (exactly west) becomes -1
  double u1 = std::atan2(force.y(), force.x()) / kPi;
  if (u1 >= 1.0) u1 -= 2.0;
  action[1] = u1;
}

}  // namespace spa
