#include "spa/baselines/baseline_policies.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spa {

namespace {

constexpr double kPi = 3.14159265358979323846;

void check_columns(const AgentArray& observations, const FlockingConfig& env, const char* who) {
  if (observations.cols() != env.observation_dim())
    throw std::invalid_argument(std::string(who) + ": observations have " +
                                std::to_string(observations.cols()) + " columns, expected " +
                                std::to_string(env.observation_dim()));
}

// the config, resolved and validated (std::invalid_argument naming the field)
FlockingConfig checked(const FlockingConfig& env) {
  FlockingConfig c = env.resolved();
  c.validate();
  return c;
}

}  // namespace

StandStillPolicy::StandStillPolicy(const FlockingConfig& env) : env_(checked(env)), layout_(env_) {}

void StandStillPolicy::act(const AgentArray& observations, AgentArray& actions) {
  check_columns(observations, env_, "StandStillPolicy::act");
  const int act_dim = layout_.action_dim();
  double still[3];
  layout_.force_to_action(Eigen::Vector2d::Zero(), 0.0, still);  // zero thrust in every mode
  actions.resize(observations.rows(), act_dim);
  for (int k = 0; k < act_dim; ++k) actions.col(k).setConstant(still[k]);
}

std::unique_ptr<Policy> StandStillPolicy::clone() const {
  return std::make_unique<StandStillPolicy>(*this);
}

CrashPolicy::CrashPolicy(const FlockingConfig& env)
    : env_(checked(env)), layout_(env_) {}

void CrashPolicy::act_one(const double* obs, double* action) const {
  const FlockingConfig& env = env_;
  const Eigen::Vector2d h = layout_.heading(obs);
  const int rays = layout_.rays();
  int nearest = -1;
  double reading = 1.0;  // a reading at the cap saw nothing
  for (int k = 0; k < env.num_rays; ++k)
    if (obs[rays + k] < reading) {
      reading = obs[rays + k];
      nearest = k;
    }
  Eigen::Vector2d dir = -h;
  if (nearest >= 0) {
    // ray k sits at (k - (num_rays - 1) / 2) * spacing from the heading, counter-clockwise
    const double angle = (nearest - (env.num_rays - 1) / 2.0) * env.ray_spacing_deg * kPi / 180.0;
    dir = Eigen::Vector2d(h.x() * std::cos(angle) - h.y() * std::sin(angle),
                          h.y() * std::cos(angle) + h.x() * std::sin(angle));
  }
  // any force beyond F_max is clipped to it: full thrust along dir
  layout_.force_to_action(1e6 * dir, action);
}

void CrashPolicy::act(const AgentArray& observations, AgentArray& actions) {
  check_columns(observations, env_, "CrashPolicy::act");
  const int act_dim = layout_.action_dim();
  actions.resize(observations.rows(), act_dim);
  // AgentArray is row-major: row i is contiguous
  for (Eigen::Index i = 0; i < observations.rows(); ++i)
    act_one(observations.data() + i * observations.cols(), actions.data() + i * act_dim);
}

std::unique_ptr<Policy> CrashPolicy::clone() const {
  return std::make_unique<CrashPolicy>(*this);
}

}  // namespace spa
