#include "mpe_spread/mpe_spread_config.hpp"

#include <cmath>
#include <optional>
#include <string>

namespace spa {

namespace {

bool finite_at_least(double x, double lo) { return std::isfinite(x) && x >= lo; }

}  // namespace

void MpeSpreadConfig::validate() const {
  // the task
  // the bound keeps an observation (4 + 2 landmarks + 4 (n - 1) values) and the O(n^2) contact
  // pass in reach: 1024 agents observe 6 138 values each
  require(num_agents >= 1 && num_agents <= kMaxEntities, "env.num_agents", num_agents, "an integer in [1, 1024]");
  require(resolved_num_landmarks() >= 1 && resolved_num_landmarks() <= kMaxEntities, "env.num_landmarks",
          resolved_num_landmarks(), "an integer in [1, 1024] (auto: env.num_agents)");
  require(finite_at_least(local_ratio, 0.0) && local_ratio <= 1.0, "env.local_ratio", local_ratio,
          "a number in [0, 1]");
  require(max_cycles >= 1, "env.max_cycles", max_cycles, ">= 1 (steps)");

  // partial observability
  require(num_agent_neighbors >= 0 && num_agent_neighbors <= kMaxNeighbors,
          "env.num_agent_neighbors", num_agent_neighbors,
          "0 (every other agent, in index order) or a count of nearest agents in [1, 1024]");
  require(num_landmark_neighbors >= 0 && num_landmark_neighbors <= kMaxNeighbors,
          "env.num_landmark_neighbors", num_landmark_neighbors,
          "0 (every landmark, in index order) or a count of nearest landmarks in [1, 1024]");
  require(!others_as_set || num_agent_neighbors > 0, "env.others_as_set",
          others_as_set ? "true" : "false",
          "false unless env.num_agent_neighbors > 0 (the set is the k nearest others)");

  // physics
  require_positive(dt, "env.dt");
  require(finite_at_least(damping, 0.0) && damping <= 1.0, "env.damping", damping,
          "a number in [0, 1] (the fraction of the velocity lost per step)");
  require_positive(agent_mass, "env.agent_mass");
  require_non_negative(sensitivity, "env.sensitivity");
  require_positive(agent_size, "env.agent_size");
  require_non_negative(contact_force, "env.contact_force");
  require_positive(contact_margin, "env.contact_margin");
  require(finite_at_least(max_speed, 0.0), "env.max_speed", max_speed,
          "a finite number >= 0 (units per time unit; 0: no limit)");
  require_positive(spawn_half_size, "env.spawn_half_size");
  require_non_negative(coverage_threshold, "env.coverage_threshold");
}

MpeSpreadConfig MpeSpreadConfig::resolved() const {
  MpeSpreadConfig c = *this;
  c.num_landmarks = resolved_num_landmarks();
  return c;
}

int MpeSpreadConfig::observation_dim() const {
  return 4 + 2 * observed_landmarks() + (other_record_size() + kCommDim) * observed_agents();
}

namespace {

// every field once, with its JSON key: to_json and from_json visit this list
template <class Config, class Visit>
void visit_fields(Config& c, Visit&& visit) {
  visit("num_agents", c.num_agents);
  visit("num_landmarks", c.num_landmarks);
  visit("local_ratio", c.local_ratio);
  visit("max_cycles", c.max_cycles);
  visit("terminate_on_success", c.terminate_on_success);
  visit("collision_penalty", c.collision_penalty);
  visit("num_agent_neighbors", c.num_agent_neighbors);
  visit("num_landmark_neighbors", c.num_landmark_neighbors);
  visit("others_as_set", c.others_as_set);
  visit("dt", c.dt);
  visit("damping", c.damping);
  visit("agent_mass", c.agent_mass);
  visit("sensitivity", c.sensitivity);
  visit("agent_size", c.agent_size);
  visit("contact_force", c.contact_force);
  visit("contact_margin", c.contact_margin);
  visit("max_speed", c.max_speed);
  visit("spawn_half_size", c.spawn_half_size);
  visit("coverage_threshold", c.coverage_threshold);
}

// an "auto" field (std::optional) reads and writes through auto_field / auto_json
Json field_json(const std::optional<int>& v) { return auto_json(v); }
template <class T>
Json field_json(const T& v) { return Json(v); }
void read_field(ConfigReader& r, const char* key, std::optional<int>& v) { r.auto_field(key, v); }
template <class T>
void read_field(ConfigReader& r, const char* key, T& v) { r.field(key, v); }

}  // namespace

void to_json(Json& j, const MpeSpreadConfig& c) {
  j = Json::object();
  visit_fields(c, [&j](const char* key, const auto& value) { j[key] = field_json(value); });
}

void from_json(const Json& j, MpeSpreadConfig& c) {
  ConfigReader r(j, "env");
  visit_fields(c, [&r](const char* key, auto& value) { read_field(r, key, value); });
  r.finish();
}

}  // namespace spa
