#include "spa/mpe_spread/mpe_spread_config.hpp"

#include "spa/core/config_fields.hpp"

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


// every field once, with its JSON key, unit and meaning: JSON in and out and the reference table
// read this list (core/config_fields.hpp); the checks, several of which read two fields or the
// entity bound, are validate()'s
template <>
struct FieldList<MpeSpreadConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(Field{"num_agents", "", "N", kAnyValue}, c.num_agents);
    visit(Field{"num_landmarks", "", "landmarks; auto: num_agents (MPE2 always makes N)", kAnyValue}, c.num_landmarks);
    visit(Field{"local_ratio", "", "weight of the local (collision) reward; the global one weighs 1 - local_ratio",
                kAnyValue},
          c.local_ratio);
    visit(Field{"max_cycles", "steps", "steps per episode; then it is truncated", kAnyValue}, c.max_cycles);
    visit(Field{"terminate_on_success", "", "MPE2's: terminate on the first step at which every landmark is covered",
                kAnyValue},
          c.terminate_on_success);
    visit(Field{"collision_penalty", "", "false: MPE2's curriculum stage 0 (no local reward); true: stage 1", kAnyValue},
          c.collision_penalty);
    visit(Field{"num_agent_neighbors", "", "0: every other agent in index order; k: the k nearest others", kAnyValue},
          c.num_agent_neighbors);
    visit(Field{"num_landmark_neighbors", "", "0: every landmark in index order; k: the k nearest", kAnyValue},
          c.num_landmark_neighbors);
    visit(Field{"others_as_set", "", "ours: the k other-agent records end with a presence flag and form a set",
                kAnyValue},
          c.others_as_set);
    visit(Field{"dt", "time units", "time step", kAnyValue}, c.dt);
    visit(Field{"damping", "", "fraction of the velocity lost each step, in [0, 1]", kAnyValue}, c.damping);
    visit(Field{"agent_mass", "", "mass of an agent", kAnyValue}, c.agent_mass);
    visit(Field{"sensitivity", "", "force per unit of action difference (MPE2's 5)", kAnyValue}, c.sensitivity);
    visit(Field{"agent_size", "units", "agent radius (centres collide closer than twice this)", kAnyValue}, c.agent_size);
    visit(Field{"contact_force", "", "contact stiffness, force per unit of (soft) penetration", kAnyValue}, c.contact_force);
    visit(Field{"contact_margin", "units", "width of the contact's softplus", kAnyValue}, c.contact_margin);
    visit(Field{"max_speed", "units per time unit", "speed limit after the velocity update; 0: none (MPE2's None)",
                kAnyValue},
          c.max_speed);
    visit(Field{"spawn_half_size", "units", "agents and landmarks are drawn uniform in [-h, h)^2", kAnyValue},
          c.spawn_half_size);
    visit(Field{"coverage_threshold", "units", "a landmark is covered when some agent's centre is closer than this",
                kAnyValue},
          c.coverage_threshold);
  }
};


void to_json(Json& j, const MpeSpreadConfig& c) { write_fields(c, j); }

void from_json(const Json& j, MpeSpreadConfig& c) { read_fields(j, c, "env"); }

std::vector<FieldRow> MpeSpreadConfig::fields() const { return field_rows(*this, "env"); }

}  // namespace spa
