#pragma once
// Reynolds' boids (1987) as a flocking controller from one agent's observation alone:
// separation, cohesion and alignment, plus target seeking and the APF controller's
// rangefinder-based obstacle avoidance (SPEC 6's collision term, from the apf section).
// The observation holds the others' positions but not their velocities, so alignment steers
// towards the velocity every agent of the flock steers to (cruise speed towards the shared
// target), which stands in for the neighbours' mean velocity. Forces in the APF's units.

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>

#include "spa/apf/apf_policy.hpp"
#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"
#include "spa/core/policy.hpp"

namespace spa {

/// The defaults; each field's unit, check and meaning are declared with it in boids_policy.cpp
/// (its FieldList), which JSON, validation and the reference table (docs/config.md) read.
struct BoidsConfig {
  double separation_distance = 1.0;        // d_sep
  double w_separation = 2.0;
  double w_cohesion = 0.1;
  double w_alignment = 1.0;
  double cruise_speed = 0.5;               // |v*|
  double w_seek = 0.5;
  std::optional<double> arrival_distance;  // auto: the env's d_arr
  double w_avoidance = 1.0;

  /// Throws std::invalid_argument naming the field, its value and what was expected.
  void validate() const;
  /// A copy with every "auto" replaced by its value, for the env's d_arr (units).
  BoidsConfig resolved(double env_arrival_distance) const;
  /// The reference table's rows of section "boids" (this config's values as the defaults).
  std::vector<FieldRow> fields() const;
};

/// JSON round trip; from_json rejects unknown keys and wrong types (section name "boids").
void to_json(Json& j, const BoidsConfig& c);
void from_json(const Json& j, BoidsConfig& c);

/// The boids force terms of one agent, world frame.
struct BoidsForces {
  Eigen::Vector2d separation = Eigen::Vector2d::Zero();
  Eigen::Vector2d cohesion = Eigen::Vector2d::Zero();
  Eigen::Vector2d alignment = Eigen::Vector2d::Zero();
  Eigen::Vector2d seek = Eigen::Vector2d::Zero();
  Eigen::Vector2d avoidance = Eigen::Vector2d::Zero();
  Eigen::Vector2d total() const { return separation + cohesion + alignment + seek + avoidance; }
};

class BoidsPolicy final : public Policy {
 public:
  /// Validates the three configs (std::invalid_argument naming the field).
  BoidsPolicy(const BoidsConfig& boids, const ApfConfig& apf, const FlockingConfig& env);

  std::string name() const override { return "boids"; }
  void act(const AgentArray& observations, AgentArray& actions) override;
  std::unique_ptr<Policy> clone() const override;

  /// One agent: obs [observation_dim] -> action [2] in the normalised box.
  void act_one(const double* obs, double* action) const;
  BoidsForces forces(const double* obs) const;

 private:
  BoidsConfig boids_;
  ApfPolicy apf_;  // observation decoding, the avoidance term, force -> action
};

}  // namespace spa
