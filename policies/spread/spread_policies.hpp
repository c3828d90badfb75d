#pragma once
// Two priors for MPE's simple_spread (docs/envs.md, "MPE's simple_spread", the priors): every
// agent picks a landmark from its own observation and a PD law drives it there.
// NearestLandmarkPolicy takes the closest landmark, conflicts unresolved (two agents may chase
// one landmark and leave another bare): the sub-optimal prior. AssignmentPolicy matches agents to
// landmarks one to one, minimising the summed distance (the Hungarian method, exact): the
// near-optimal reference. Both read the observation through the env's slices (self_vel,
// landmarks, others) and write the five action components through spread_force_to_action.

#include <memory>
#include <string>
#include <vector>

#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"
#include "spa/core/policy.hpp"
#include "spa/mpe_spread/mpe_spread_config.hpp"

namespace spa {

/// The PD law both priors steer with: force = mass (kp e - kd v) for the offset e to the target
/// and the own velocity v, kp and kd placing both closed-loop poles of the env's discrete
/// dynamics (p += v dt; v = (1 - damping) v + force / mass dt) at `pole`:
/// kp = ((1 - pole) / dt)^2, kd = (2 - damping - 2 pole) / dt. pole 0 is deadbeat (at rest on
/// the target in two steps, unsaturated); the force is scaled back, direction kept, so that no
/// component exceeds what the action box can ask for (sensitivity).
struct SpreadControllerConfig {
  double pole = 0.3;  // declared with its check and meaning in spread_policies.cpp

  /// Throws std::invalid_argument naming the field, its value and what was expected.
  void validate() const;
  /// The reference table's rows of section "spread".
  std::vector<FieldRow> fields() const;
};

/// JSON round trip; from_json rejects unknown keys and wrong types (section name "spread").
void to_json(Json& j, const SpreadControllerConfig& c);
void from_json(const Json& j, SpreadControllerConfig& c);

/// The force (fx, fy) as an action in [-1, 1]^5: no_action 0, move_right - move_left = fx /
/// sensitivity and move_up - move_down = fy / sensitivity split symmetrically (each clipped),
/// so that the env's a = (u + 1) / 2 gives sensitivity (a[2] - a[1]) = fx where |fx| <=
/// sensitivity.
void spread_force_to_action(double fx, double fy, double sensitivity, double* action);

/// A one-to-one assignment of rows to columns of cost [rows, cols] (row-major) with the least
/// summed cost: min(rows, cols) pairs, row_to_col[r] a column or -1 for a row left out (rows >
/// cols). The Hungarian method with potentials, O(min^2 max).
std::vector<int> min_cost_assignment(const std::vector<double>& cost, int rows, int cols);

/// What both priors share: the observation layout, the gains, the PD law; subclasses say which
/// landmark each agent heads for.
class SpreadPolicyBase : public Policy {
 public:
  SpreadPolicyBase(const MpeSpreadConfig& env, const SpreadControllerConfig& controller);
  void act(const AgentArray& observations, AgentArray& actions) override;
  /// One agent: obs [observation_dim] -> action [5] in the normalised box.
  void act_one(const double* obs, double* action) const;

 protected:
  /// The landmark record (in the observation's landmarks slice) agent `obs` heads for, or -1 to
  /// brake where it is.
  virtual int target_record(const double* obs) const = 0;

  MpeSpreadConfig env_;
  SpreadControllerConfig controller_;
  int vel_ = 0, landmarks_ = 0, others_ = 0;  ///< slice offsets
  int num_landmarks_ = 0;  ///< landmark records that are landmarks (the rest is padding)
  int num_others_ = 0;     ///< other-agent records that are agents (the rest is padding)
  int other_size_ = 2;     ///< values per other-agent record
  double kp_ = 0.0, kd_ = 0.0;
};

/// Each agent drives to its closest observed landmark (ties by record order).
class NearestLandmarkPolicy final : public SpreadPolicyBase {
 public:
  explicit NearestLandmarkPolicy(const MpeSpreadConfig& env,
                                 const SpreadControllerConfig& controller = SpreadControllerConfig{});
  std::string name() const override { return "nearest-landmark"; }
  std::unique_ptr<Policy> clone() const override;

 private:
  int target_record(const double* obs) const override;
};

/// Each agent solves the assignment of the agents it observes (itself and the others) to the
/// landmarks it observes, minimising the summed distance, and drives to its own; an agent left
/// without a landmark (more agents than landmarks) brakes.
class AssignmentPolicy final : public SpreadPolicyBase {
 public:
  explicit AssignmentPolicy(const MpeSpreadConfig& env,
                            const SpreadControllerConfig& controller = SpreadControllerConfig{});
  std::string name() const override { return "assignment"; }
  std::unique_ptr<Policy> clone() const override;

 private:
  int target_record(const double* obs) const override;
};

}  // namespace spa
