#include "boids/boids_policy.hpp"

#include <cmath>
#include <stdexcept>

namespace spa {

void BoidsConfig::validate() const {
  require_positive(separation_distance, "boids.separation_distance");
  require_non_negative(w_separation, "boids.w_separation");
  require_non_negative(w_cohesion, "boids.w_cohesion");
  require_non_negative(w_alignment, "boids.w_alignment");
  require_non_negative(cruise_speed, "boids.cruise_speed");
  require_non_negative(w_seek, "boids.w_seek");
  if (arrival_distance) require_positive(*arrival_distance, "boids.arrival_distance");
  require_non_negative(w_avoidance, "boids.w_avoidance");
}

BoidsConfig BoidsConfig::resolved(double env_arrival_distance) const {
  BoidsConfig c = *this;
  c.arrival_distance = arrival_distance.value_or(env_arrival_distance);
  return c;
}

void to_json(Json& j, const BoidsConfig& c) {
  j = Json{{"separation_distance", c.separation_distance}, {"w_separation", c.w_separation},
           {"w_cohesion", c.w_cohesion},   {"w_alignment", c.w_alignment},
           {"cruise_speed", c.cruise_speed}, {"w_seek", c.w_seek},
           {"arrival_distance", auto_json(c.arrival_distance)}, {"w_avoidance", c.w_avoidance}};
}

void from_json(const Json& j, BoidsConfig& c) {
  ConfigReader r(j, "boids");
  r.field("separation_distance", c.separation_distance)
      .field("w_separation", c.w_separation)
      .field("w_cohesion", c.w_cohesion)
      .field("w_alignment", c.w_alignment)
      .field("cruise_speed", c.cruise_speed)
      .field("w_seek", c.w_seek)
      .auto_field("arrival_distance", c.arrival_distance)
      .field("w_avoidance", c.w_avoidance);
  r.finish();
}

BoidsPolicy::BoidsPolicy(const BoidsConfig& boids, const ApfConfig& apf, const FlockingConfig& env)
    : boids_(boids.resolved(env.resolved_arrival_distance())), apf_(apf, env) {
  boids_.validate();
}

std::unique_ptr<Policy> BoidsPolicy::clone() const { return std::make_unique<BoidsPolicy>(*this); }

BoidsForces BoidsPolicy::forces(const double* obs) const {
  const FlockingConfig& env = apf_.env_config();
  const double scale = env.resolved_map_size();  // observation -> units
  BoidsForces f;

  // separation and cohesion from the others' offsets
  const FlockingLayout& layout = apf_.layout();
  int others = 0;  // present (under env.neighbours the padding is skipped)
  Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();
  for (int j = 0; j < layout.num_others(); ++j) {
    if (!layout.other_present(obs, j)) continue;
    ++others;
    const double* o = layout.other(obs, j);
    const Eigen::Vector2d rel(o[0] * scale, o[1] * scale);
    offset_sum += rel;
    const double d = rel.norm();
    if (d > 0.0 && d < boids_.separation_distance)
      f.separation -= boids_.w_separation * (boids_.separation_distance - d) /
                      boids_.separation_distance * rel / d;
  }
  if (others > 0) f.cohesion = boids_.w_cohesion * offset_sum / others;

  // alignment to the flock's common velocity v*, and seeking, both towards the target
  const Eigen::Vector2d to_target(obs[layout.target()] * scale, obs[layout.target() + 1] * scale);
  const double d_tar = to_target.norm();
  const Eigen::Vector2d e_target = d_tar > 0.0 ? Eigen::Vector2d(to_target / d_tar) : Eigen::Vector2d::Zero();
  const int v_at = layout.velocity();
  const Eigen::Vector2d v(obs[v_at] * env.max_speed, obs[v_at + 1] * env.max_speed);
  const Eigen::Vector2d v_star =
      boids_.cruise_speed * std::min(1.0, d_tar / *boids_.arrival_distance) * e_target;
  f.alignment = boids_.w_alignment * (v_star - v);
  f.seek = boids_.w_seek * e_target;

  f.avoidance = boids_.w_avoidance * apf_.collision_force(obs);
  return f;
}

void BoidsPolicy::act_one(const double* obs, double* action) const {
  apf_.force_to_action(forces(obs).total(), action);
}

void BoidsPolicy::act(const AgentArray& observations, AgentArray& actions) {
  act_rows(observations, actions, apf_.env_config().observation_dim(),
           apf_.env_config().action_dim(), "BoidsPolicy::act",
           [this](const double* obs, double* action) { act_one(obs, action); });
}

}  // namespace spa
