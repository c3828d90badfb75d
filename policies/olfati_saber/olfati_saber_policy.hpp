#pragma once
// Olfati-Saber's flocking algorithm with obstacles ("Flocking for multi-agent dynamic systems:
// algorithms and theory", IEEE TAC 2006, Algorithm 2) from one agent's observation alone:
//   u = u_alpha + u_beta + u_gamma
//   u_alpha = c1_alpha sum_j phi_alpha(||q_j - q_i||_sigma) n_ij          (alpha-lattice)
//   u_beta  = c1_beta sum_k phi_beta(||q_k - q_i||_sigma) n_ik
//             + c2_beta sum_k b_ik (p_k - p_i)                              (beta-agents)
//   u_gamma = -c1_gamma sigma_1(q_i - q_r) - c2_gamma (p_i - p_r)          (gamma-agent)
// with the sigma-norm ||z||_sigma = (sqrt(1 + eps ||z||^2) - 1) / eps, n_ij = sigma_eps(q_j -
// q_i) = (q_j - q_i) / sqrt(1 + eps ||q_j - q_i||^2), the bump rho_h, phi_alpha(z) =
// rho_h(z / r_alpha) phi(z - d_alpha), phi(z) = ((a + b) sigma_1(z + c) + a - b) / 2,
// c = |a - b| / sqrt(4ab), phi_beta(z) = rho_h(z / d_beta)(sigma_1(z - d_beta) - 1).
// What the observation forces us to change, each said where it is done:
//   - the alpha consensus term c2_alpha sum_j a_ij (p_j - p_i) needs the others' velocities,
//     which the observation does not hold: it is left out (the gamma damping aligns velocities);
//   - a beta-agent is the point a rangefinder hits (q_i + s_k e_k, s_k the reading plus the
//     agent radius), its velocity the agent's own projected on the surface, whose normal is
//     taken as the ray's direction (the observation holds no surface normal);
//   - the gamma-agent is the target: q_r its centre, p_r = 0.
// Lengths in units, velocities in units/step, the result in the APF's force units.

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "spa/apf/apf_policy.hpp"
#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"
#include "spa/core/policy.hpp"

namespace spa {

/// The defaults; each field's unit, check and meaning are declared with it in
/// olfati_saber_policy.cpp (its FieldList), which JSON, validation and the reference table
/// (docs/config.md) read.
struct OlfatiSaberConfig {
  double epsilon = 0.1;
  double a = 5.0;
  double b = 5.0;
  double h_alpha = 0.2;
  double h_beta = 0.9;
  double desired_distance = 1.2;   // d
  double range_ratio = 1.2;
  double obstacle_distance = 1.0;  // d'
  double c1_alpha = 0.2;
  double c1_beta = 1.0;
  double c2_beta = 0.5;
  double c1_gamma = 1.0;
  double c2_gamma = 0.5;

  /// Throws std::invalid_argument naming the field, its value and what was expected.
  void validate() const;
  /// The reference table's rows of section "olfati_saber" (this config's values as the defaults).
  std::vector<FieldRow> fields() const;
};

/// JSON round trip; from_json rejects unknown keys and wrong types (section "olfati_saber").
void to_json(Json& j, const OlfatiSaberConfig& c);
void from_json(const Json& j, OlfatiSaberConfig& c);

namespace olfati_saber {
/// ||z||_sigma for a distance |z| = d.
double sigma_norm(double d, double epsilon);
/// rho_h(z): 1 on [0, h), (1 + cos(pi (z - h) / (1 - h))) / 2 on [h, 1], 0 elsewhere.
double bump(double z, double h);
/// sigma_1(z) = z / sqrt(1 + z^2).
double sigma_1(double z);
}  // namespace olfati_saber

struct OlfatiSaberForces {
  Eigen::Vector2d alpha = Eigen::Vector2d::Zero();
  Eigen::Vector2d beta = Eigen::Vector2d::Zero();
  Eigen::Vector2d gamma = Eigen::Vector2d::Zero();
  Eigen::Vector2d total() const { return alpha + beta + gamma; }
};

class OlfatiSaberPolicy final : public Policy {
 public:
  /// Validates both configs (std::invalid_argument naming the field).
  OlfatiSaberPolicy(const OlfatiSaberConfig& config, const FlockingConfig& env);

  std::string name() const override { return "olfati-saber"; }
  void act(const AgentArray& observations, AgentArray& actions) override;
  std::unique_ptr<Policy> clone() const override;

  void act_one(const double* obs, double* action) const;
  OlfatiSaberForces forces(const double* obs) const;

  /// phi_alpha and phi_beta of a sigma-norm distance (for tests).
  double phi_alpha(double z) const;
  double phi_beta(double z) const;

 private:
  OlfatiSaberConfig c_;
  FlockingConfig env_;
  FlockingLayout layout_;  // where the observation's fields sit; heading; force -> action
  double r_alpha_ = 0.0, d_alpha_ = 0.0, d_beta_ = 0.0, phi_c_ = 0.0;
  std::vector<double> ray_cos_, ray_sin_;  // [num_rays]: each ray's angle from the heading
};

}  // namespace spa
