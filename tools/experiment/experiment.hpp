#pragma once
// The whole configuration of one experiment as one JSON document: "env_name" (the registry's
// entry, docs/envs.md), that env's sections (flocking's env, apf, boids, olfati_saber), and the
// generic ones: eval, learner, ppo, train. Shared by spa-cli and the Python package; torch-free. This
// layer sits above environments/ and policies/: it reaches them only through the registry.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "spa/core/evaluator.hpp"
#include "spa/core/policy.hpp"
#include "spa/experiment/env_registry.hpp"
#include "spa/learn/learn_config.hpp"
#include "spa/learn/ppo_config.hpp"

namespace spa {

class ExperimentConfig {
 public:
  /// The flocking env's defaults (the paper's experiment).
  ExperimentConfig();
  /// The defaults of the env called `env_name`: its sections, then the generic sections with
  /// its entry's default patch; std::invalid_argument naming the envs for another name.
  explicit ExperimentConfig(const std::string& env_name);
  ExperimentConfig(const ExperimentConfig& other);
  ExperimentConfig& operator=(const ExperimentConfig& other);
  ExperimentConfig(ExperimentConfig&&) noexcept = default;
  ExperimentConfig& operator=(ExperimentConfig&&) noexcept = default;
  ~ExperimentConfig();

  const std::string& env_name() const { return env_name_; }
  const EnvEntry& entry() const { return env_entry(env_name_); }
  /// The env's sections (flocking(c) gives the flocking ones typed).
  const EnvSections& sections() const { return *sections_; }
  EnvSections& sections() { return *sections_; }

  EvalConfig eval;
  LearnerConfig learner;
  PpoConfig ppo;  ///< the PPO family's section (learn/ppo_config.hpp)
  TrainConfig train;

 private:
  std::string env_name_;
  std::unique_ptr<EnvSections> sections_;
};

Json to_json(const ExperimentConfig& c);

/// The env an experiment document names ("env_name"; documents without it are flocking's).
std::string env_name_of(const Json& doc);

/// The presets of c's env (`--preset NAME`), in documentation order; each a patch over the
/// defaults. For flocking, literal: SPEC 2 and 5 exactly as written (polar actions, whose angle
/// the learner wraps; r_col, r_cross in px every step), where the defaults deviate on the
/// evidence of docs/spec-choices.md.
std::vector<std::string> preset_names(const std::string& env_name = default_env_name());
/// Every env's presets for help texts: "literal (flocking: SPEC 2 and 5 as written; ...)".
std::string preset_help();
/// The patch of a preset of the env; std::invalid_argument naming the env's presets otherwise.
Json preset_patch(const std::string& name, const std::string& env_name = default_env_name());

/// Defaults (or `base`), then the preset (empty: none), then the JSON file (only the keys it
/// has), then the env file, then each "--set a.b=v"; unknown keys anywhere are errors; every
/// section is validated, and the "auto" fields resolved (so config.json records the values a run
/// used). Throws std::invalid_argument. `base` is the starting point (the defaults, or a run's
/// config.json). `env` (empty: the file's env_name, else base's) picks the env: when it is not
/// base's, the start is that env's defaults, which is refused for a run's config (base_is_run).
ExperimentConfig load_experiment(const std::optional<std::filesystem::path>& config_file,
                                 const std::vector<std::string>& overrides,
                                 const std::optional<std::filesystem::path>& env_config_file = {},
                                 ExperimentConfig base = {}, const std::string& preset = "",
                                 const std::string& env = "", bool base_is_run = false);

/// Applies the sections present in `patch` over `c` (only the keys it has); unknown sections or
/// keys, a section of another env, or an env_name other than c's throw std::invalid_argument.
/// Does not validate.
void apply_patch(const Json& patch, ExperimentConfig& c);
/// Validates every section and train.prior against the env's priors (std::invalid_argument
/// naming the field).
void validate(const ExperimentConfig& c);

/// The built-in policies of c's env (evaluate --policy), priors first, as the entry lists them.
const std::vector<std::string>& policy_names(const ExperimentConfig& c);
/// A built-in policy of c's env by name; std::invalid_argument naming the env's policies (and
/// the env that has it, when another does) for another name.
std::unique_ptr<Policy> make_policy(const std::string& name, const ExperimentConfig& c);
/// The env c describes.
std::unique_ptr<MultiAgentEnv> make_env(const ExperimentConfig& c);

/// A copy with every "auto" field replaced by its value for this config's number of agents.
ExperimentConfig resolved(ExperimentConfig c);

/// A run's recorded config (every "auto" field resolved at its n) with the fields that follow n
/// back to "auto" wherever the recorded value is the one the auto rule gives at the recorded n:
/// evaluating a run at another number of agents then scales them as a fresh config would, and
/// at the same n resolves them to the same values.
ExperimentConfig with_n_rules_restored(ExperimentConfig run);

/// A run's config.json from its (resolved) config: the fields that follow the number of agents
/// as "auto", the rule itself (so that the run flown at another n scales them with nothing to
/// undo), and beside the sections a "resolved" object holding the value each of those had in
/// this run, for a reader (never read back).
Json run_document(const ExperimentConfig& run);
/// A run's config.json read back for flying it, not resolved (the caller resolves it at the n it
/// flies): a document with "resolved" (written from 2026-12-24 on) keeps its rules as written; an
/// older one, which recorded the numbers, has them restored (with_n_rules_restored).
ExperimentConfig run_config_from_json(const Json& doc);

/// Parses a document holding every section (config.json of a run); validates and resolves.
ExperimentConfig experiment_from_json(const Json& doc);

/// run_config_from_json and experiment_from_json of a run's config.json file: a bad value throws
/// std::invalid_argument naming the file ("'runs/r/config.json': invalid env.num_agents = 0: ...").
ExperimentConfig run_config_from_file(const std::filesystem::path& config_json);
ExperimentConfig experiment_from_file(const std::filesystem::path& config_json);

}  // namespace spa
