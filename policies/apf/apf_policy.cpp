#include "spa/apf/apf_policy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spa {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

}  // namespace

ApfPolicy::ApfPolicy(const ApfConfig& apf, const FlockingConfig& env)
    : apf_(apf.resolved(env.resolved_arrival_distance())), env_(env.resolved()), layout_(env_) {
  apf_.validate();
  env_.validate();


  // normalised observation -> units: positions were divided by G * unit_px px = G units,
  // readings by d_detect units
  position_scale_ = env_.resolved_map_size();
  range_scale_ = env_.detect_range;

  // ray k sits at (k - (num_rays - 1) / 2) * spacing from the heading, counter-clockwise
  rays_.reserve(env_.num_rays);
  for (int k = 0; k < env_.num_rays; ++k) {
    const double angle_deg = (k - 0.5 * (env_.num_rays - 1)) * env_.ray_spacing_deg;
    const double delta = apf_.collision_delta_per_30deg * std::abs(angle_deg) / 30.0;
    require(delta <= 1.0, "apf.collision_delta_per_30deg", apf_.collision_delta_per_30deg,
            "a value with 1 - delta_k >= 0 for every ray (the outermost ray is " +
                std::to_string(std::abs(angle_deg)) + " deg from the heading)");
    rays_.push_back({std::cos(angle_deg * kDegToRad), std::sin(angle_deg * kDegToRad),
                     apf_.beta_col * (1.0 - delta)});
  }
}

std::unique_ptr<Policy> ApfPolicy::clone() const { return std::make_unique<ApfPolicy>(*this); }

void ApfPolicy::act(const AgentArray& observations, AgentArray& actions) {
  const int dim = layout_.observation_dim();
  if (observations.cols() != dim)
    throw std::invalid_argument("ApfPolicy::act: observations have " +
                                std::to_string(observations.cols()) + " columns: expected " +
                                std::to_string(dim));
  const int act_dim = layout_.action_dim();
  actions.resize(observations.rows(), act_dim);
  // AgentArray is row-major: row i is contiguous
  for (Eigen::Index i = 0; i < observations.rows(); ++i)
    act_one(observations.data() + i * dim, actions.data() + i * act_dim);
}

void ApfPolicy::act_one(const double* obs, double* action) const {
  force_to_action(apf_force(obs), action);
}

Eigen::Vector2d ApfPolicy::heading(const double* obs) const { return layout_.heading(obs); }

ApfForces ApfPolicy::apf_forces(const double* obs) const {
  ApfForces f;

  // navigation: beta_nav * min(d_tar, d_arr) * e_target
  const Eigen::Vector2d to_target(obs[0] * position_scale_, obs[1] * position_scale_);
  const double d_tar = to_target.norm();
  if (d_tar > 0.0)
    f.nav = (*apf_.beta_nav * std::min(d_tar, *apf_.arrival_distance) / d_tar) * to_target;

  // flocking and crossing both read the other agents' offsets (units); under env.neighbours
  // the flock is the agent's neighbours, the padding skipped
  Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();
  const double d_cross = apf_.crossing_safe_distance;
  int present = 0;
  for (int j = 0; j < layout_.num_others(); ++j) {
    if (!layout_.other_present(obs, j)) continue;
    ++present;
    const double* o = layout_.other(obs, j);
    const Eigen::Vector2d rel(o[0] * position_scale_, o[1] * position_scale_);
    offset_sum += rel;
    const double d_j = rel.norm();
    if (d_j >= d_cross) continue;
    // coincident agents have no direction to push apart along: no force (the env has already
    // ended the episode by crossing); otherwise d is capped below so the force stays finite
    if (d_j == 0.0) continue;
    const double d = std::max(d_j, apf_.repulsion_min_distance);
    const double magnitude = apf_.beta_cross * 2.0 * (1.0 / d - 1.0 / d_cross) / (d * d);
    f.cross -= (magnitude / d_j) * rel;  // away from j
  }

  // flocking: a constant pull of beta_flock * d_fs once outside d_fs of the flock centre
  if (present > 0) {
    // `others` averages the others present (all n - 1 unless env.neighbours pads); `all` also
    // averages self, whose offset is 0
    const double divisor = env_.flock_centre == FlockCentre::kAll ? present + 1 : present;
    const Eigen::Vector2d to_centre = offset_sum / divisor;
    const double d_f = to_centre.norm();
    if (d_f > apf_.flock_safe_distance)
      f.flock = (apf_.beta_flock * apf_.flock_safe_distance / d_f) * to_centre;
  }

  f.col = collision_force(obs);
  return f;
}

Eigen::Vector2d ApfPolicy::collision_force(const double* obs) const {
  // per ray with d_k < d_col, beta_col (1 - delta_k)(1/d_k - 1/d_col)/d_k^2, against the ray
  Eigen::Vector2d col = Eigen::Vector2d::Zero();
  const Eigen::Vector2d h = heading(obs);
  const double d_col = apf_.collision_safe_distance;
  for (int k = 0; k < env_.num_rays; ++k) {
    const double reading = obs[layout_.rays() + k];
    // a reading at the cap saw nothing (matters only if d_col >= d_detect)
    if (reading >= 1.0) continue;
    const double d_k = reading * range_scale_;
    if (d_k >= d_col) continue;
    const double d = std::max(d_k, apf_.repulsion_min_distance);
    const Ray& ray = rays_[k];
    const double magnitude = ray.gain * (1.0 / d - 1.0 / d_col) / (d * d);
    // ray direction in the world: the heading rotated by the ray's angle
    const Eigen::Vector2d dir(h.x() * ray.cos_rel - h.y() * ray.sin_rel,
                              h.y() * ray.cos_rel + h.x() * ray.sin_rel);
    col -= magnitude * dir;
  }
  return col;
}

void ApfPolicy::force_to_action(const Eigen::Vector2d& force, double* action) const {
  layout_.force_to_action(force, std::min(force.norm() * apf_.force_scale, layout_.max_force()),
                          action);
}

}  // namespace spa
