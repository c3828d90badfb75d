#include "spa/experiment/experiment.hpp"

#include <algorithm>

namespace spa {

namespace {

const char* const kGenericSections[] = {"eval", "learner", "ppo", "train"};

bool is_generic(const std::string& section) {
  return std::find(std::begin(kGenericSections), std::end(kGenericSections), section) !=
         std::end(kGenericSections);
}

/// The other env whose defaults have `key` ("env.num_obstacles", "apf"), or "" when none does:
/// so that a field of another env's section is named as such.
std::string other_env_with(const std::string& key, const std::string& env_name) {
  std::string pointer = "/" + key;
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  for (const auto& e : env_entries()) {
    if (e.name == env_name) continue;
    Json doc;
    e.defaults()->write(doc);
    if (doc.contains(Json::json_pointer(pointer))) return e.name;
  }
  return "";
}

/// `of_run`: the experiment is a run's (evaluate --run, ...), whose env cannot be chosen again.
[[noreturn]] void refuse_other_env(const std::string& key, const std::string& owner, const ExperimentConfig& c,
                                   bool of_run = false) {
  throw std::invalid_argument("invalid " + key + ": a field of env " + owner + ", and this " +
                              (of_run ? "run's" : "experiment's") + " env is " + c.env_name() +
                              " (its fields: `config --print-defaults --env " + c.env_name() + "`; " +
                              (of_run ? "a run flies only the env it was trained on)" : "or choose --env " + owner + ")"));
}

}  // namespace

ExperimentConfig::ExperimentConfig() : ExperimentConfig(default_env_name()) {}

ExperimentConfig::ExperimentConfig(const std::string& env_name)
    : env_name_(env_name), sections_(env_entry(env_name).defaults()) {
  const Json& patch = entry().default_patch;
  if (!patch.empty()) apply_patch(patch, *this);
}

ExperimentConfig::ExperimentConfig(const ExperimentConfig& other)
    : eval(other.eval),
      learner(other.learner),
      ppo(other.ppo),
      train(other.train),
      env_name_(other.env_name_),
      sections_(other.sections_->clone()) {}

ExperimentConfig& ExperimentConfig::operator=(const ExperimentConfig& other) {
  if (this != &other) *this = ExperimentConfig(other);
  return *this;
}

ExperimentConfig::~ExperimentConfig() = default;

namespace {

// run_document's object of resolved values, beside the sections
const char* const kResolvedKey = "resolved";

}  // namespace

Json to_json(const ExperimentConfig& c) {
  Json j;
  c.sections().write(j);
  j["env_name"] = c.env_name();
  j["eval"] = c.eval;
  j["learner"] = c.learner;
  j["ppo"] = c.ppo;
  j["train"] = c.train;
  return j;
}

std::string env_name_of(const Json& doc) {
  if (!doc.is_object() || !doc.contains("env_name")) return default_env_name();
  const Json& name = doc.at("env_name");
  if (!name.is_string())
    throw std::invalid_argument("invalid env_name = " + name.dump() + ": expected one of " +
                                choice_list(env_names()));
  env_entry(name.get<std::string>());  // an unknown name is refused here, naming the envs
  return name.get<std::string>();
}

void apply_patch(const Json& patch, ExperimentConfig& c) {
  if (!patch.is_object())
    throw std::invalid_argument("invalid config document " + patch.dump().substr(0, 60) + ": expected a JSON object");
  if (patch.contains("env_name") && env_name_of(patch) != c.env_name())
    throw std::invalid_argument("invalid env_name = " + patch.at("env_name").dump() + ": this experiment's env is " +
                                c.env_name() + " (the env is chosen first, by --env or the config file's env_name)");
  const auto owned = c.sections().section_names();
  std::string unknown;
  for (const auto& item : patch.items()) {
    const std::string& section = item.key();
    // a run's config.json (run_document) carries its resolved values for a reader: never applied
    if (section == "env_name" || section == kResolvedKey) continue;
    if (std::find(owned.begin(), owned.end(), section) != owned.end() || is_generic(section)) continue;
    const std::string owner = other_env_with(section, c.env_name());
    if (!owner.empty()) refuse_other_env(section, owner, c);
    unknown += (unknown.empty() ? "" : ", ") + section;
  }
  if (!unknown.empty())
    throw std::invalid_argument("unknown config section(s): " + unknown + " (env " + c.env_name() +
                                " has: env_name, " + [&] {
                                  std::string s;
                                  for (const auto& o : owned) s += o + ", ";
                                  return s;
                                }() + "eval, learner, ppo, train)");
  // each from_json assigns only the keys it finds, so the rest keep their current values
  for (const auto& section : owned) {
    if (!patch.contains(section)) continue;
    const Json& doc = patch.at(section);
    try {
      c.sections().apply(section, doc);
    } catch (const std::invalid_argument&) {
      // a key another env's section has: named as such, not as a typo
      if (doc.is_object())
        for (const auto& item : doc.items()) {
          const std::string key = section + "." + item.key();
          Json own;
          c.sections().write(own);
          if (own.at(section).contains(item.key())) continue;
          const std::string owner = other_env_with(key, c.env_name());
          if (!owner.empty()) refuse_other_env(key, owner, c);
        }
      throw;
    }
  }
  ConfigReader r(patch, "");
  if (const Json* s = r.section("eval")) from_json(*s, c.eval);
  if (const Json* s = r.section("learner")) from_json(*s, c.learner);
  if (const Json* s = r.section("ppo")) from_json(*s, c.ppo);
  if (const Json* s = r.section("train")) from_json(*s, c.train);
}

void validate(const ExperimentConfig& c) {
  c.sections().validate();
  c.eval.validate();
  c.learner.validate();
  c.ppo.validate();
  c.train.validate();
  validate_with_train(c.ppo, c.train.env_steps, run_kind(c.learner) == RunKind::kOnPolicy);
  const auto& priors = c.entry().priors;
  if (std::find(priors.begin(), priors.end(), c.train.prior) == priors.end()) {
    std::string allowed;
    for (const auto& p : priors) allowed += (allowed.empty() ? "" : " | ") + p;
    const std::string owner = [&]() -> std::string {
      for (const auto& e : env_entries())
        if (std::find(e.priors.begin(), e.priors.end(), c.train.prior) != e.priors.end()) return e.name;
      return "";
    }();
    require(false, "train.prior", c.train.prior,
            "one of " + allowed + (c.env_name() == default_env_name() ? "" : " (the priors of env " + c.env_name() + ")") +
                (owner.empty() ? "" : "; " + c.train.prior + " is a prior of env " + owner));
  }
  c.sections().check_learner(c.learner);
  // BC fits actors only: the attention network is a critic's, so under BC it would be the set
  // network's shared actor under another name (checked here, across the learner's fields, to
  // leave learn_config's own checks as they are)
  if (is_behaviour_cloning(c.learner) && c.learner.network == NetworkKind::kAttention)
    throw std::invalid_argument("invalid learner.network = attention with learner.algo = " + c.learner.algo +
                                ": behaviour cloning trains no critic, and attention is the critic's; expected mlp "
                                "(an actor per agent) or set (one shared actor)");
}

std::vector<std::string> preset_names(const std::string& env_name) {
  std::vector<std::string> names;
  for (const auto& p : env_entry(env_name).presets) names.push_back(p.first);
  return names;
}

std::string preset_help() {
  std::string help;
  for (const auto& e : env_entries())
    for (std::size_t k = 0; k < e.presets.size(); ++k)
      help += (help.empty() ? "" : "; ") + e.presets[k].first + " (env " + e.name +
              (k < e.preset_help.size() ? ": " + e.preset_help[k] : std::string()) + ")";
  return help.empty() ? std::string("none") : help;
}

Json preset_patch(const std::string& name, const std::string& env_name) {
  const EnvEntry& e = env_entry(env_name);
  for (const auto& p : e.presets)
    if (p.first == name) return p.second;
  std::string list;
  for (const auto& p : e.presets) list += (list.empty() ? "" : " | ") + p.first;
  throw std::invalid_argument("invalid --preset = " + name + ": " +
                              (list.empty() ? "env " + env_name + " has no presets"
                                            : "expected " + list +
                                                  (env_name == default_env_name() ? "" : " (the presets of env " + env_name + ")")) +
                              [&] {
                                // a preset of another env: named as such
                                for (const auto& other : env_entries())
                                  for (const auto& p : other.presets)
                                    if (other.name != env_name && p.first == name)
                                      return "; " + name + " is a preset of env " + other.name;
                                return std::string();
                              }());
}

const std::vector<std::string>& policy_names(const ExperimentConfig& c) { return c.entry().policies; }

std::unique_ptr<Policy> make_policy(const std::string& name, const ExperimentConfig& c) {
  const auto& names = policy_names(c);
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string owner;
    for (const auto& e : env_entries())
      if (owner.empty() && e.name != c.env_name() &&
          std::find(e.policies.begin(), e.policies.end(), name) != e.policies.end())
        owner = e.name;
    throw std::invalid_argument("invalid policy = " + name + ": expected " + choice_list(names) +
                                (c.env_name() == default_env_name() ? "" : " (the policies of env " + c.env_name() + ")") +
                                (owner.empty() ? "" : "; " + name + " flies env " + owner));
  }
  return c.sections().make_policy(name);
}

std::unique_ptr<MultiAgentEnv> make_env(const ExperimentConfig& c) { return c.sections().make_env(); }

ExperimentConfig resolved(ExperimentConfig c) {
  c.sections().resolve();
  return c;
}

namespace {

// a whole document (every section, or a run's config.json) on the env it names, validated, its
// "auto" fields as written
ExperimentConfig parsed_unresolved(const Json& doc) {
  ExperimentConfig c(env_name_of(doc));
  apply_patch(doc, c);
  validate(c);
  return c;
}

}  // namespace

ExperimentConfig with_n_rules_restored(ExperimentConfig run) {
  run.sections().restore_n_rules();
  return run;
}

Json run_document(const ExperimentConfig& run) {
  Json doc = to_json(with_n_rules_restored(run));
  const Json values = to_json(resolved(run));
  Json res = Json::object();
  for (const auto& [section, fields] : doc.items()) {
    if (!fields.is_object()) continue;
    for (const auto& [key, value] : fields.items())
      if (value == "auto" && values.at(section).at(key) != "auto") res[section][key] = values.at(section).at(key);
  }
  doc[kResolvedKey] = res;
  return doc;
}

ExperimentConfig run_config_from_json(const Json& doc) {
  if (!doc.is_object() || !doc.contains(kResolvedKey)) return with_n_rules_restored(experiment_from_json(doc));
  return parsed_unresolved(doc);
}

ExperimentConfig experiment_from_json(const Json& doc) { return resolved(parsed_unresolved(doc)); }

namespace {

template <class Parse>
ExperimentConfig from_file(const std::filesystem::path& file, Parse parse) {
  const Json doc = read_json_file(file);  // names the file itself when it cannot
  try {
    return parse(doc);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("'" + file.string() + "': " + e.what());
  }
}

}  // namespace

ExperimentConfig run_config_from_file(const std::filesystem::path& config_json) {
  return from_file(config_json, [](const Json& d) { return run_config_from_json(d); });
}

ExperimentConfig experiment_from_file(const std::filesystem::path& config_json) {
  return from_file(config_json, [](const Json& d) { return experiment_from_json(d); });
}

ExperimentConfig load_experiment(const std::optional<std::filesystem::path>& config_file,
                                 const std::vector<std::string>& overrides,
                                 const std::optional<std::filesystem::path>& env_config_file,
                                 ExperimentConfig base, const std::string& preset, const std::string& env,
                                 bool base_is_run) {
  const Json file = config_file ? read_json_file(*config_file) : Json();
  std::string name = env;
  if (!env.empty()) env_entry(env);  // an unknown --env first, naming the envs
  if (config_file && file.is_object() && file.contains("env_name")) {
    const std::string in_file = env_name_of(file);
    if (!name.empty() && name != in_file)
      throw std::invalid_argument("--env " + name + " and --config " + config_file->string() +
                                  " (env_name = " + in_file + ") name different envs");
    name = in_file;
  }
  ExperimentConfig c = std::move(base);
  if (!name.empty() && name != c.env_name()) {
    if (base_is_run)
      throw std::invalid_argument("--env " + name + ": the run was trained on env " + c.env_name() +
                                  " (a run is evaluated on its own env)");
    c = ExperimentConfig(name);
  }
  if (!preset.empty()) apply_patch(preset_patch(preset, c.env_name()), c);
  // layered as patches, not merged documents: a file that sets learner.algo then sets the
  // flags that preset implies, instead of conflicting with the defaults' flags
  if (config_file) apply_patch(file, c);
  if (env_config_file) apply_patch(Json{{"env", read_json_file(*env_config_file)}}, c);
  for (const auto& assignment : overrides) {
    // apply_override checks that the key exists and the value's type fits
    Json doc = to_json(c);
    const std::string key = assignment.substr(0, assignment.find('='));
    try {
      apply_override(doc, assignment);
    } catch (const std::invalid_argument&) {
      const std::string owner = key == assignment ? "" : other_env_with(key, c.env_name());
      if (!owner.empty()) refuse_other_env(key, owner, c, base_is_run);
      throw;
    }
    if (key == "env_name")
      throw std::invalid_argument("invalid --set env_name: the env is chosen with --env NAME");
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
