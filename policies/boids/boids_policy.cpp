#include "spa/boids/boids_policy.hpp"

#include "spa/core/config_fields.hpp"

#include <cmath>
#include <stdexcept>

namespace spa {

// every field once: its key, unit, help and own check (core/config_fields.hpp)
template <>
struct FieldList<BoidsConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(Field{"separation_distance", "units", "others closer than this push apart (th_cross)", kPositive},
          c.separation_distance);
    visit(Field{"w_separation", "", "per other: w (d_sep - d) / d_sep, away from it", kNonNegative}, c.w_separation);
    visit(Field{"w_cohesion", "", "times the offset (units) to the others' mean position", kNonNegative}, c.w_cohesion);
    visit(Field{"w_alignment", "", "times (v* - v), units/step", kNonNegative}, c.w_alignment);
    visit(Field{"cruise_speed", "units/step", "|v*| far from the target (v_max)", kNonNegative}, c.cruise_speed);
    visit(Field{"w_seek", "", "a constant pull towards the target", kNonNegative}, c.w_seek);
    visit(Field{"arrival_distance", "units", "v* slows linearly inside it; auto: the env's d_arr", kPositive},
          c.arrival_distance);
    visit(Field{"w_avoidance", "", "times the APF collision term", kNonNegative}, c.w_avoidance);
  }
};

void BoidsConfig::validate() const { check_fields(*this, "boids"); }

std::vector<FieldRow> BoidsConfig::fields() const { return field_rows(*this, "boids"); }

BoidsConfig BoidsConfig::resolved(double env_arrival_distance) const {
  BoidsConfig c = *this;
  c.arrival_distance = arrival_distance.value_or(env_arrival_distance);
  return c;
}

void to_json(Json& j, const BoidsConfig& c) { write_fields(c, j); }

void from_json(const Json& j, BoidsConfig& c) { read_fields(j, c, "boids"); }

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
