#include "baselines/baseline_policies.hpp"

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

}  // namespace

StandStillPolicy::StandStillPolicy(const FlockingConfig& env) : decoder_(ApfConfig{}, env) {}

void StandStillPolicy::act(const AgentArray& observations, AgentArray& actions) {
  check_columns(observations, decoder_.env_config(), "StandStillPolicy::act");
  const int act_dim = decoder_.env_config().action_dim();
  double still[3];
  decoder_.force_to_action(Eigen::Vector2d::Zero(), still);  // zero thrust in every action mode
  actions.resize(observations.rows(), act_dim);
  for (int k = 0; k < act_dim; ++k) actions.col(k).setConstant(still[k]);
}

std::unique_ptr<Policy> StandStillPolicy::clone() const {
  return std::make_unique<StandStillPolicy>(decoder_.env_config());
}

CrashPolicy::CrashPolicy(const FlockingConfig& env)
    : decoder_(ApfConfig{}, env), rays_offset_(2 + 2 * (env.num_agents - 1)) {}

void CrashPolicy::act_one(const double* obs, double* action) const {
  const FlockingConfig& env = decoder_.env_config();
  const Eigen::Vector2d h = decoder_.heading(obs);
  int nearest = -1;
  double reading = 1.0;  // a reading at the cap saw nothing
  for (int k = 0; k < env.num_rays; ++k)
    if (obs[rays_offset_ + k] < reading) {
      reading = obs[rays_offset_ + k];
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
  decoder_.force_to_action(1e6 * dir, action);
}

void CrashPolicy::act(const AgentArray& observations, AgentArray& actions) {
  check_columns(observations, decoder_.env_config(), "CrashPolicy::act");
  const int act_dim = decoder_.env_config().action_dim();
  actions.resize(observations.rows(), act_dim);
  // AgentArray is row-major: row i is contiguous
  for (Eigen::Index i = 0; i < observations.rows(); ++i)
    act_one(observations.data() + i * observations.cols(), actions.data() + i * act_dim);
}

std::unique_ptr<Policy> CrashPolicy::clone() const {
  return std::make_unique<CrashPolicy>(decoder_.env_config());
}

}  // namespace spa
