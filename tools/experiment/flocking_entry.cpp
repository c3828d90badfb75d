#include "spa/experiment/flocking_entry.hpp"

#include "spa/apf/apf_policy.hpp"
#include "spa/baselines/baseline_policies.hpp"
#include "spa/experiment/experiment.hpp"
#include "spa/flocking/episode_render.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/flocking/flocking_spec.hpp"
#include "spa/learn/learn_config.hpp"

namespace spa {

std::unique_ptr<EnvSections> FlockingSections::clone() const {
  return std::make_unique<FlockingSections>(*this);
}

std::vector<std::string> FlockingSections::section_names() const {
  return {"env", "apf", "boids", "olfati_saber"};
}

void FlockingSections::write(Json& doc) const {
  doc["env"] = env;
  doc["apf"] = apf;
  doc["boids"] = boids;
  doc["olfati_saber"] = olfati_saber;
}

// each from_json assigns only the keys it finds, so the rest keep their current values
void FlockingSections::apply(const std::string& section, const Json& patch) {
  if (section == "env") from_json(patch, env);
  else if (section == "apf") from_json(patch, apf);
  else if (section == "boids") from_json(patch, boids);
  else if (section == "olfati_saber") from_json(patch, olfati_saber);
  else throw std::invalid_argument("the flocking env has no section '" + section + "'");
}

void FlockingSections::validate() const {
  env.validate();
  apf.validate();
  boids.validate();
  olfati_saber.validate();
}

void FlockingSections::check_learner(const LearnerConfig& learner) const {
  // the set network pools over the observation's neighbour records
  if (shared_networks(learner) && env.neighbours == 0)
    throw std::invalid_argument(
        std::string("invalid learner.network = ") + network_kind_name(learner.network) +
        " with env.neighbours = 0: the " + network_kind_name(learner.network) +
        " network reads each agent's k nearest neighbours; set env.neighbours = k (e.g. env.neighbours=6)");
}

void FlockingSections::resolve() {
  env = env.resolved();
  const double d_arr = *env.arrival_distance;
  apf = apf.resolved(d_arr);
  boids = boids.resolved(d_arr);
}

void FlockingSections::restore_n_rules() {
  // the auto rules at the run's own n, from a copy with every such field set to auto
  FlockingSections rules = *this;
  rules.env.map_size.reset();
  rules.env.spawn_radius.reset();
  rules.env.arrival_distance.reset();
  rules.env.flock_threshold.reset();
  rules.env.spawn = SpawnMethod::kAuto;
  rules.apf.arrival_distance.reset();
  rules.apf.beta_nav.reset();
  rules.boids.arrival_distance.reset();
  rules.resolve();
  auto restore = [](std::optional<double>& field, const std::optional<double>& rule) {
    if (field && rule && *field == *rule) field.reset();
  };
  restore(env.map_size, rules.env.map_size);
  restore(env.spawn_radius, rules.env.spawn_radius);
  restore(env.arrival_distance, rules.env.arrival_distance);
  restore(env.flock_threshold, rules.env.flock_threshold);
  if (env.spawn == rules.env.spawn) env.spawn = SpawnMethod::kAuto;
  // the APF and boids rules read the env's d_arr: restored only when it follows n too
  if (!env.arrival_distance) {
    restore(apf.arrival_distance, rules.apf.arrival_distance);
    restore(boids.arrival_distance, rules.boids.arrival_distance);
  }
  if (!apf.arrival_distance) restore(apf.beta_nav, rules.apf.beta_nav);
}

std::vector<FieldRow> FlockingSections::field_rows() const {
  std::vector<FieldRow> rows;
  for (auto section : {env.fields(), apf.fields(), boids.fields(), olfati_saber.fields()})
    for (auto& r : section) rows.push_back(std::move(r));
  return rows;
}

std::unique_ptr<MultiAgentEnv> FlockingSections::make_env() const {
  return std::make_unique<FlockingEnv>(env);
}

namespace {

// the priors, then the reward's reference points
const PolicyRow<FlockingSections> kPolicies[] = {
    {"apf", "apf (the paper's sub-optimal policy)", true,
     [](const FlockingSections& c) -> std::unique_ptr<Policy> {
       return std::make_unique<ApfPolicy>(c.apf, c.env);
     }},
    {"boids", "boids", true, [](const FlockingSections& c) -> std::unique_ptr<Policy> {
       return std::make_unique<BoidsPolicy>(c.boids, c.apf, c.env);
     }},
    {"olfati-saber", "olfati-saber (other flocking controllers, docs/priors.md)", true,
     [](const FlockingSections& c) -> std::unique_ptr<Policy> {
       return std::make_unique<OlfatiSaberPolicy>(c.olfati_saber, c.env);
     }},
    {"still", "still (zero thrust)", false, [](const FlockingSections& c) -> std::unique_ptr<Policy> {
       return std::make_unique<StandStillPolicy>(c.env);
     }},
    {"crash", "crash (full thrust into the nearest obstacle seen)", false,
     [](const FlockingSections& c) -> std::unique_ptr<Policy> {
       return std::make_unique<CrashPolicy>(c.env);
     }},
};

}  // namespace

std::unique_ptr<Policy> FlockingSections::make_policy(const std::string& name) const {
  return make_policy_from(kPolicies, *this, "flocking", name);
}

EnvEntry flocking_env_entry() {
  EnvEntry e;
  e.name = "flocking";
  e.summary = "the paper's 2-D flocking task (SPEC): agents, obstacles, rangefinders, a target";
  e.defaults = [] { return std::make_unique<FlockingSections>(); };
  add_policies(e, kPolicies);
  e.episode_spec = flocking_episode_spec;
  e.reference_label = "APF controller";
  e.presets.emplace_back(
      "literal",
      Json{{"env", {{"action_mode", "polar"}, {"proximity_unit", "px"}, {"proximity_penalty", "every_step"}}}});
  e.preset_help.emplace_back("SPEC 2 and 5 as written; see docs/spec-choices.md");
  e.action_mapping = [](const EnvSections& sections) {
    const FlockingConfig& env = dynamic_cast<const FlockingSections&>(sections).env;
    const std::string f_max = "F_max = agent_mass * max_accel = " + Json(env.agent_mass * env.max_accel).dump();
    // the force is applied as SPEC 2's dynamics say (docs/env.md); these are ActionMode's rules
    switch (env.action_mode) {
      case ActionMode::kPolar:
        return "env.action_mode = polar: u = (u0, u1), force magnitude (u0 + 1) / 2 * F_max, heading u1 * pi; " + f_max;
      case ActionMode::kCartesian:
        return "env.action_mode = cartesian: u = (u0, u1), force (u0, u1) * F_max, scaled back onto |F| <= F_max; " +
               f_max;
      case ActionMode::kPolarAbs:
        return "env.action_mode = polar_abs: u = (u0, u1), force magnitude |u0| * F_max, heading u1 * pi; " + f_max;
      case ActionMode::kPolarVector:
        return "env.action_mode = polar_vector: u = (u0, u1, u2), force magnitude |u0| * F_max, heading "
               "atan2(u2, u1) (0 where u1 = u2 = 0); " + f_max;
    }
    return std::string("env.action_mode unknown");
  };
  e.render = [](const EnvSections& sections, Policy& policy, std::uint64_t seed, const std::string& title) {
    FlockingEnv env(dynamic_cast<const FlockingSections&>(sections).env);
    const EpisodeTrace trace = record_episode(env, policy, seed);
    RenderOptions ro;
    ro.title = title;
    return RenderedEpisode{render_svg(trace, ro), to_json(trace), outcome_name(trace.outcome), trace.length()};
  };
  return e;
}

const FlockingSections& flocking(const ExperimentConfig& c) {
  if (const auto* s = dynamic_cast<const FlockingSections*>(&c.sections())) return *s;
  throw std::invalid_argument("this needs env flocking, and the experiment's env is " + c.env_name());
}

FlockingSections& flocking(ExperimentConfig& c) {
  return const_cast<FlockingSections&>(flocking(static_cast<const ExperimentConfig&>(c)));
}

}  // namespace spa
