#include "spa/olfati_saber/olfati_saber_policy.hpp"

#include "spa/core/config_fields.hpp"

#include <cmath>
#include <stdexcept>

namespace spa {

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

namespace {

bool unit_interval(double x) { return std::isfinite(x) && x >= 0.0 && x < 1.0; }
bool above_one(double x) { return std::isfinite(x) && x > 1.0; }

}  // namespace

// every field once: its key, unit, help and own check (core/config_fields.hpp)
template <>
struct FieldList<OlfatiSaberConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(Field{"epsilon", "", "eps of the sigma-norm", kPositive}, c.epsilon);
    visit(Field{"a", "", "a of phi (attraction), 0 < a <= b", kPositive}, c.a);
    visit(Field{"b", "", "b of phi (repulsion), >= a", kAnyValue}, c.b);
    visit(Field{"h_alpha", "", "bump parameter of the alpha interactions", {unit_interval, "in [0, 1)"}}, c.h_alpha);
    visit(Field{"h_beta", "", "bump parameter of the beta interactions", {unit_interval, "in [0, 1)"}}, c.h_beta);
    visit(Field{"desired_distance", "units", "d: the lattice spacing (above th_cross = 1)", kPositive}, c.desired_distance);
    visit(Field{"range_ratio", "", "r = range_ratio * d, the interaction range",
                {above_one, "a finite number > 1 (the range must exceed the spacing)"}},
          c.range_ratio);
    visit(Field{"obstacle_distance", "units", "d': the distance kept from obstacles", kPositive}, c.obstacle_distance);
    visit(Field{"c1_alpha", "", "gain of the alpha (agent) gradient term", kNonNegative}, c.c1_alpha);
    visit(Field{"c1_beta", "", "gain of the beta (obstacle) gradient term", kNonNegative}, c.c1_beta);
    visit(Field{"c2_beta", "", "gain of the beta (obstacle) velocity term", kNonNegative}, c.c2_beta);
    visit(Field{"c1_gamma", "", "gain of the gamma (target) position term", kNonNegative}, c.c1_gamma);
    visit(Field{"c2_gamma", "", "gain of the gamma (target) velocity term", kNonNegative}, c.c2_gamma);
  }
};

void OlfatiSaberConfig::validate() const {
  check_fields(*this, "olfati_saber");
  require(std::isfinite(b) && b >= a, "olfati_saber.b", b, "a finite number >= olfati_saber.a");
}

std::vector<FieldRow> OlfatiSaberConfig::fields() const { return field_rows(*this, "olfati_saber"); }

void to_json(Json& j, const OlfatiSaberConfig& c) { write_fields(c, j); }

void from_json(const Json& j, OlfatiSaberConfig& c) { read_fields(j, c, "olfati_saber"); }

namespace olfati_saber {

double sigma_norm(double d, double epsilon) { return (std::sqrt(1.0 + epsilon * d * d) - 1.0) / epsilon; }

double bump(double z, double h) {
  if (z < 0.0 || z > 1.0) return 0.0;
  if (z < h) return 1.0;
  return 0.5 * (1.0 + std::cos(kPi * (z - h) / (1.0 - h)));
}

double sigma_1(double z) { return z / std::sqrt(1.0 + z * z); }

}  // namespace olfati_saber

using olfati_saber::bump;
using olfati_saber::sigma_1;
using olfati_saber::sigma_norm;

OlfatiSaberPolicy::OlfatiSaberPolicy(const OlfatiSaberConfig& config, const FlockingConfig& env)
    : c_(config), env_(env.resolved()), layout_(env_) {
  c_.validate();
  env_.validate();
  r_alpha_ = sigma_norm(c_.range_ratio * c_.desired_distance, c_.epsilon);
  d_alpha_ = sigma_norm(c_.desired_distance, c_.epsilon);
  d_beta_ = sigma_norm(c_.obstacle_distance, c_.epsilon);
  phi_c_ = std::abs(c_.a - c_.b) / std::sqrt(4.0 * c_.a * c_.b);
  for (int k = 0; k < env.num_rays; ++k) {
    const double angle = (k - 0.5 * (env.num_rays - 1)) * env.ray_spacing_deg * kPi / 180.0;
    ray_cos_.push_back(std::cos(angle));
    ray_sin_.push_back(std::sin(angle));
  }
}

std::unique_ptr<Policy> OlfatiSaberPolicy::clone() const {
  return std::make_unique<OlfatiSaberPolicy>(*this);
}

double OlfatiSaberPolicy::phi_alpha(double z) const {
  const double phi = 0.5 * ((c_.a + c_.b) * sigma_1(z - d_alpha_ + phi_c_) + (c_.a - c_.b));
  return bump(z / r_alpha_, c_.h_alpha) * phi;
}

double OlfatiSaberPolicy::phi_beta(double z) const {
  return bump(z / d_beta_, c_.h_beta) * (sigma_1(z - d_beta_) - 1.0);
}

OlfatiSaberForces OlfatiSaberPolicy::forces(const double* obs) const {
  const FlockingConfig& env = env_;
  const double scale = env.resolved_map_size();  // observation -> units
  const double eps = c_.epsilon;
  const int others = layout_.num_others();
  const int rays_at = layout_.rays(), v_at = layout_.velocity();
  const Eigen::Vector2d p(obs[v_at] * env.max_speed, obs[v_at + 1] * env.max_speed);
  OlfatiSaberForces f;

  // alpha: the lattice among the agents (gradient term only, see the header)
  for (int j = 0; j < others; ++j) {
    if (!layout_.other_present(obs, j)) continue;  // env.neighbours' padding
    const double* o = layout_.other(obs, j);
    const Eigen::Vector2d q_ij(o[0] * scale, o[1] * scale);  // q_j - q_i
    const double d = q_ij.norm();
    const Eigen::Vector2d n_ij = q_ij / std::sqrt(1.0 + eps * d * d);
    f.alpha += c_.c1_alpha * phi_alpha(sigma_norm(d, eps)) * n_ij;
  }

  // beta: one agent per ray that hits something within range
  const Eigen::Vector2d h = layout_.heading(obs);
  for (int k = 0; k < env.num_rays; ++k) {
    const double reading = obs[rays_at + k];
    if (reading >= 1.0) continue;  // at the cap: nothing seen
    const double cos_k = ray_cos_[static_cast<std::size_t>(k)], sin_k = ray_sin_[static_cast<std::size_t>(k)];
    const Eigen::Vector2d e(h.x() * cos_k - h.y() * sin_k, h.y() * cos_k + h.x() * sin_k);
    const double s = reading * env.detect_range + env.agent_radius;  // centre to the hit point
    const Eigen::Vector2d q_ik = s * e;
    const double z = sigma_norm(s, eps);
    const Eigen::Vector2d n_ik = q_ik / std::sqrt(1.0 + eps * s * s);
    const Eigen::Vector2d p_k = p - e * e.dot(p);  // own velocity on the surface (normal = ray)
    f.beta += c_.c1_beta * phi_beta(z) * n_ik + c_.c2_beta * bump(z / d_beta_, c_.h_beta) * (p_k - p);
  }

  // gamma: navigation to the target (q_r - q_i in the observation), p_r = 0
  const Eigen::Vector2d q_r(obs[layout_.target()] * scale, obs[layout_.target() + 1] * scale);
  const double d_r = q_r.norm();
  f.gamma = c_.c1_gamma * q_r / std::sqrt(1.0 + d_r * d_r) - c_.c2_gamma * p;
  return f;
}

void OlfatiSaberPolicy::act_one(const double* obs, double* action) const {
  layout_.force_to_action(forces(obs).total(), action);
}

void OlfatiSaberPolicy::act(const AgentArray& observations, AgentArray& actions) {
  act_rows(observations, actions, layout_.observation_dim(), layout_.action_dim(),
           "OlfatiSaberPolicy::act",
           [this](const double* obs, double* action) { act_one(obs, action); });
}

}  // namespace spa
