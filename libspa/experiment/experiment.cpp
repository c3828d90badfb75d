#include "experiment/experiment.hpp"

#include "baselines/baseline_policies.hpp"

namespace spa {

Json to_json(const ExperimentConfig& c) {
  Json j;
  j["env"] = c.env;
  j["apf"] = c.apf;
  j["boids"] = c.boids;
  j["olfati_saber"] = c.olfati_saber;
  j["eval"] = c.eval;
  j["learner"] = c.learner;
  j["train"] = c.train;
  return j;
}

// each from_json assigns only the keys it finds, so the rest keep their current values
void apply_patch(const Json& patch, ExperimentConfig& c) {
  ConfigReader r(patch, "");
  if (const Json* s = r.section("env")) from_json(*s, c.env);
  if (const Json* s = r.section("apf")) from_json(*s, c.apf);
  if (const Json* s = r.section("boids")) from_json(*s, c.boids);
  if (const Json* s = r.section("olfati_saber")) from_json(*s, c.olfati_saber);
  if (const Json* s = r.section("eval")) from_json(*s, c.eval);
  if (const Json* s = r.section("learner")) from_json(*s, c.learner);
  if (const Json* s = r.section("train")) from_json(*s, c.train);
  r.finish();
}

void validate(const ExperimentConfig& c) {
  c.env.validate();
  c.apf.validate();
  c.boids.validate();
  c.olfati_saber.validate();
  c.eval.validate();
  c.learner.validate();
  c.train.validate();
  // across sections: the set network pools over the observation's neighbour records
  if (c.learner.network == NetworkKind::kSet && c.env.neighbours == 0)
    throw std::invalid_argument(
        "invalid learner.network = set with env.neighbours = 0: the set network reads each "
        "agent's k nearest neighbours; set env.neighbours = k (e.g. env.neighbours=6)");
}

ExperimentConfig resolved(ExperimentConfig c) {
  c.env = c.env.resolved();
  const double d_arr = *c.env.arrival_distance;
  c.apf = c.apf.resolved(d_arr);
  c.boids = c.boids.resolved(d_arr);
  return c;
}

ExperimentConfig with_n_rules_restored(ExperimentConfig run) {
  // the auto rules at the run's own n, from a copy with every such field set to auto
  ExperimentConfig rules = run;
  rules.env.map_size.reset();
  rules.env.spawn_radius.reset();
  rules.env.arrival_distance.reset();
  rules.env.flock_threshold.reset();
  rules.apf.arrival_distance.reset();
  rules.apf.beta_nav.reset();
  rules.boids.arrival_distance.reset();
  rules = resolved(rules);
  auto restore = [](std::optional<double>& field, const std::optional<double>& rule) {
    if (field && rule && *field == *rule) field.reset();
  };
  restore(run.env.map_size, rules.env.map_size);
  restore(run.env.spawn_radius, rules.env.spawn_radius);
  restore(run.env.arrival_distance, rules.env.arrival_distance);
  restore(run.env.flock_threshold, rules.env.flock_threshold);
  // the APF and boids rules read the env's d_arr: restored only when it follows n too
  if (!run.env.arrival_distance) {
    restore(run.apf.arrival_distance, rules.apf.arrival_distance);
    restore(run.boids.arrival_distance, rules.boids.arrival_distance);
  }
  if (!run.apf.arrival_distance) restore(run.apf.beta_nav, rules.apf.beta_nav);
  return run;
}

const std::vector<std::string>& preset_names() {
  static const std::vector<std::string> names = {"literal"};
  return names;
}

std::string preset_list() {
  std::string list;
  for (const auto& n : preset_names()) list += (list.empty() ? "" : " | ") + n;
  return list;
}

Json preset_patch(const std::string& name) {
  if (name == "literal")
    return Json{{"env", {{"action_mode", "polar"}, {"proximity_unit", "px"}, {"proximity_penalty", "every_step"}}}};
  throw std::invalid_argument("invalid --preset = " + name + ": expected " + preset_list());
}

namespace {

/// A hand-written policy of make_policy, built from the experiment's sections.
struct NamedPolicy {
  const char* name;
  std::unique_ptr<Policy> (*make)(const ExperimentConfig& c);
};

// the priors in prior_names()' order, then the reward's reference points
const NamedPolicy kPolicies[] = {
    {"apf", [](const ExperimentConfig& c) -> std::unique_ptr<Policy> {
       return std::make_unique<ApfPolicy>(c.apf, c.env);
     }},
    {"boids", [](const ExperimentConfig& c) -> std::unique_ptr<Policy> {
       return std::make_unique<BoidsPolicy>(c.boids, c.apf, c.env);
     }},
    {"olfati-saber", [](const ExperimentConfig& c) -> std::unique_ptr<Policy> {
       return std::make_unique<OlfatiSaberPolicy>(c.olfati_saber, c.env);
     }},
    {"still", [](const ExperimentConfig& c) -> std::unique_ptr<Policy> {
       return std::make_unique<StandStillPolicy>(c.env);
     }},
    {"crash", [](const ExperimentConfig& c) -> std::unique_ptr<Policy> {
       return std::make_unique<CrashPolicy>(c.env);
     }},
};

}  // namespace

const std::vector<std::string>& policy_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& p : kPolicies) n.emplace_back(p.name);
    return n;
  }();
  return names;
}

std::string policy_list() {
  const auto& names = policy_names();
  std::string list;
  for (std::size_t k = 0; k < names.size(); ++k)
    list += (k == 0 ? "" : k + 1 == names.size() ? " or " : ", ") + names[k];
  return list;
}

std::unique_ptr<Policy> make_policy(const std::string& name, const ExperimentConfig& c) {
  for (const auto& p : kPolicies)
    if (name == p.name) return p.make(c);
  throw std::invalid_argument("invalid policy = " + name + ": expected " + policy_list());
}

ExperimentConfig experiment_from_json(const Json& doc) {
  ExperimentConfig c;
  apply_patch(doc, c);
  validate(c);
  return resolved(std::move(c));
}

ExperimentConfig load_experiment(const std::optional<std::filesystem::path>& config_file,
                                 const std::vector<std::string>& overrides,
                                 const std::optional<std::filesystem::path>& env_config_file,
                                 ExperimentConfig base, const std::string& preset) {
  ExperimentConfig c = std::move(base);
  if (!preset.empty()) apply_patch(preset_patch(preset), c);
  // layered as patches, not merged documents: a file that sets learner.algo then sets the
  // flags that preset implies, instead of conflicting with the defaults' flags
  if (config_file) apply_patch(read_json_file(*config_file), c);
  if (env_config_file) apply_patch(Json{{"env", read_json_file(*env_config_file)}}, c);
  for (const auto& assignment : overrides) {
    // apply_override checks that the key exists and the value's type fits
    Json doc = to_json(c);
    apply_override(doc, assignment);
    const std::string key = assignment.substr(0, assignment.find('='));
    const Json::json_pointer ptr("/" + [&] {
      std::string p = key;
      for (auto& ch : p)
        if (ch == '.') ch = '/';
      return p;
    }());
    Json patch;
    patch[ptr] = doc[ptr];
    apply_patch(patch, c);
  }
  validate(c);
  return resolved(std::move(c));
}

}  // namespace spa
