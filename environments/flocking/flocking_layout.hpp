#pragma once
// The flocking env's observation and action layout, declared once (SPEC 2 and 3): where each
// field of an agent's observation sits, how an action becomes a force under env.action_mode and
// a force an action, and the heading an observation implies. The env declares its BoxSpecs'
// named slices from it and steps through action_to_force; the APF controller, the other priors
// and the baselines read observations and write actions through a FlockingLayout instead of
// computing offsets and encodings of their own.

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "spa/core/types.hpp"
#include "spa/flocking/flocking_config.hpp"

namespace spa {

/// u1 is an angle over pi: wrapped periodically into [-1, 1).
double wrap_unit_angle(double u);

/// One agent's action u (env.action_mode's components, each clipped to [-1, 1] first) -> the
/// force (fx, fy) and its magnitude `force`, in the units of `max_force` (F_max).
void action_to_force(ActionMode mode, const double* u, double max_force, double& fx, double& fy,
                     double& force);

class FlockingLayout {
 public:
  explicit FlockingLayout(const FlockingConfig& env);

  // observation columns (SPEC 3), each normalised: target - self over G (2), the others, the
  // rangefinder readings over d_detect, the velocity over v_max (2). The others: the n - 1 others'
  // offsets over G in index order (2 each), or under env.neighbours = k the k nearest, nearest
  // first, each (offset over G, relative velocity over 2 v_max, present 1 / padding 0)
  int target() const { return 0; }
  int others() const { return 2; }
  /// entries in the others' slice: n - 1, or k
  int num_others() const { return num_others_; }
  /// columns per entry: 2, or 5 under env.neighbours
  int other_stride() const { return other_stride_; }
  /// entry j's offset (2 columns; then its relative velocity when other_stride() is 5)
  const double* other(const double* obs, int j) const { return obs + 2 + j * other_stride_; }
  /// whether entry j is an agent (false only for the padding of env.neighbours)
  bool other_present(const double* obs, int j) const {
    return other_stride_ == 2 || obs[2 + j * other_stride_ + 4] > 0.5;
  }
  int rays() const { return rays_; }
  int num_rays() const { return num_rays_; }
  int velocity() const { return velocity_; }
  int observation_dim() const { return velocity_ + 2; }
  /// "target", "others", "rays", "velocity" (others is empty for one agent)
  std::vector<Slice> observation_slices() const;

  ActionMode action_mode() const { return action_mode_; }
  int action_dim() const { return action_dim_; }
  /// polar, polar_abs: "thrust", "angle"; cartesian: "force" (2); polar_vector: "thrust",
  /// "direction" (2)
  std::vector<Slice> action_slices() const;
  /// F_max = agent_mass * max_accel, units/step^2
  double max_force() const { return max_force_; }

  /// Unit heading recovered from an observation, by the env's rule (SPEC 3): the velocity's
  /// direction, or the target's when |v| < heading_min_speed_px px/step, or +x when the agent also
  /// sits on the target.
  Eigen::Vector2d heading(const double* obs) const;

  /// The action applying `magnitude` (units/step^2, at most F_max) along `force`'s direction;
  /// a force of zero (or NaN) length gives the zero-force action whatever `magnitude` is:
  /// polar u0 = -1, every other mapping u0 = 0, and the angle or direction 0.
  void force_to_action(const Eigen::Vector2d& force, double magnitude, double* action) const;
  /// The same with the magnitude min(|force|, F_max): a force in units/step^2, clipped.
  void force_to_action(const Eigen::Vector2d& force, double* action) const {
    force_to_action(force, std::min(force.norm(), max_force_), action);
  }

 private:
  int num_others_ = 0, other_stride_ = 2, num_rays_ = 0, rays_ = 0, velocity_ = 0, action_dim_ = 2;
  ActionMode action_mode_ = ActionMode::kCartesian;
  double max_force_ = 0.0;       // units/step^2
  double speed_scale_px_ = 0.0;  // observation -> px/step: max_speed * unit_px
  double heading_min_speed_px_ = 0.0;
};

}  // namespace spa
