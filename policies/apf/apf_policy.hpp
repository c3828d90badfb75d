#pragma once
// The paper's sub-optimal policy mu: an artificial-potential-field controller (SPEC section 6).
// A pure function of one agent's observation (SPEC section 3) and the two configs: it recovers
// distances from the normalised observation and never sees the simulator's state.

#include <Eigen/Core>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "spa/apf/apf_config.hpp"
#include "spa/core/policy.hpp"
#include "spa/flocking/flocking_config.hpp"
#include "spa/flocking/flocking_layout.hpp"

namespace spa {

/// The four APF forces of one agent, in APF units (dimensionless), world frame (y up).
struct ApfForces {
  Eigen::Vector2d nav = Eigen::Vector2d::Zero();    ///< F_nav, towards the target
  Eigen::Vector2d flock = Eigen::Vector2d::Zero();  ///< F_flock, towards the flock centre
  Eigen::Vector2d col = Eigen::Vector2d::Zero();    ///< sum over rays of F_col,k
  Eigen::Vector2d cross = Eigen::Vector2d::Zero();  ///< sum over other agents of F_cross,j

  Eigen::Vector2d total() const { return nav + flock + col + cross; }
};

/// act() of a policy that decodes one observation at a time: act_one(obs_row, action_row) on
/// every row. Throws std::invalid_argument naming `who` when the column count is not obs_dim.
template <class ActOne>
void act_rows(const AgentArray& observations, AgentArray& actions, int obs_dim, int act_dim,
              const char* who, const ActOne& act_one) {
  if (observations.cols() != obs_dim)
    throw std::invalid_argument(std::string(who) + ": observations have " +
                                std::to_string(observations.cols()) + " columns: expected " +
                                std::to_string(obs_dim));
  actions.resize(observations.rows(), act_dim);
  // AgentArray is row-major: row i is contiguous
  for (Eigen::Index i = 0; i < observations.rows(); ++i)
    act_one(observations.data() + i * obs_dim, actions.data() + i * act_dim);
}

class ApfPolicy final : public Policy {
 public:
  /// Validates both configs (std::invalid_argument naming the field), and that every ray keeps
  /// 1 - delta_k >= 0 so that no obstacle attracts.
  ApfPolicy(const ApfConfig& apf, const FlockingConfig& env);

  std::string name() const override { return "apf"; }

  /// observations [n_agents, observation_dim] -> actions [n_agents, 2] in [-1, 1] x [-1, 1).
  /// Throws std::invalid_argument when the column count is not env.observation_dim().
  void act(const AgentArray& observations, AgentArray& actions) override;

  std::unique_ptr<Policy> clone() const override;

  /// One agent: obs [observation_dim] -> action [2] = (u0, u1) in the normalised box.
  /// No allocation; safe to call concurrently on one object.
  void act_one(const double* obs, double* action) const;

  /// The joint force F = F_nav + F_flock + sum_k F_col,k + sum_j F_cross,j in APF units.
  Eigen::Vector2d apf_force(const double* obs) const { return apf_forces(obs).total(); }

  /// F term by term (for tests and diagnostics).
  ApfForces apf_forces(const double* obs) const;
  /// The collision term alone, sum_k F_col,k (what apf_forces(obs).col holds).
  Eigen::Vector2d collision_force(const double* obs) const;

  /// Unit heading recovered from the observation (FlockingLayout::heading).
  Eigen::Vector2d heading(const double* obs) const;

  /// A force in APF units -> the action of env.action_mode applying min(|F| * force_scale,
  /// F_max) along F (FlockingLayout::force_to_action; polar: u0 = 2 * magnitude / F_max - 1,
  /// u1 = angle / pi wrapped into [-1, 1), F = 0 gives (-1, 0)).
  void force_to_action(const Eigen::Vector2d& force, double* action) const;
  const FlockingLayout& layout() const { return layout_; }

  const ApfConfig& apf_config() const { return apf_; }
  const FlockingConfig& env_config() const { return env_; }

 private:
  // one rangefinder, fixed by the configs: its direction in the heading's frame and its gain
  struct Ray {
    double cos_rel;  // cos of the angle from the heading (counter-clockwise)
    double sin_rel;
    double gain;     // beta_col * (1 - delta_k)
  };

  ApfConfig apf_;
  FlockingConfig env_;
  std::vector<Ray> rays_;    // [num_rays], in observation order
  FlockingLayout layout_;    // where the observation's fields sit; heading; force -> action
  double position_scale_ = 0.0;  // observation -> units: map_size
  double range_scale_ = 0.0;     // reading -> units: detect_range
};

}  // namespace spa
