#pragma once
// The whole configuration of one experiment, composed from every component's config struct,
// as one JSON document with a section per component: env, apf, boids, olfati_saber, eval,
// learner, train. Shared by spa-cli and the Python package; torch-free.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apf/apf_config.hpp"
#include "boids/boids_policy.hpp"
#include "core/evaluator.hpp"
#include "core/policy.hpp"
#include "flocking/flocking_config.hpp"
#include "learn/learn_config.hpp"
#include "olfati_saber/olfati_saber_policy.hpp"

namespace spa {

struct ExperimentConfig {
  FlockingConfig env;
  ApfConfig apf;
  BoidsConfig boids;
  OlfatiSaberConfig olfati_saber;
  EvalConfig eval;
  LearnerConfig learner;
  TrainConfig train;
};

Json to_json(const ExperimentConfig& c);

/// Named presets (`--preset NAME`): a patch over the defaults, in documentation order.
///   literal: SPEC 2 and 5 exactly as written (polar actions, whose angle the learner wraps;
///            r_col, r_cross in px every step), where the defaults deviate on the evidence of
///            docs/spec-choices.md.
const std::vector<std::string>& preset_names();
/// Their names joined as "a | b", for messages and help.
std::string preset_list();
/// The patch of a preset; std::invalid_argument naming the presets for an unknown one.
Json preset_patch(const std::string& name);

/// Defaults (or `base`), then the preset (empty: none), then the JSON file (only the keys it
/// has), then the env file, then each "--set a.b=v"; unknown keys anywhere are errors; every
/// section is validated, and the "auto" fields resolved (so config.json records the values a run
/// used). Throws std::invalid_argument. `base` is the starting point (the defaults, or a run's
/// config.json).
ExperimentConfig load_experiment(const std::optional<std::filesystem::path>& config_file,
                                 const std::vector<std::string>& overrides,
                                 const std::optional<std::filesystem::path>& env_config_file = {},
                                 ExperimentConfig base = {}, const std::string& preset = "");

/// Applies the sections present in `patch` over `c` (only the keys it has); unknown sections or
/// keys throw std::invalid_argument. Does not validate.
void apply_patch(const Json& patch, ExperimentConfig& c);
/// Validates every section (std::invalid_argument naming the field).
void validate(const ExperimentConfig& c);

/// The hand-written policies make_policy builds, in documentation order: the priors (every name
/// of prior_names(), train.prior's choices) then still, crash (the reward's reference points).
const std::vector<std::string>& policy_names();
/// policy_names() as "a, b, ... or z", for messages.
std::string policy_list();

/// A hand-written policy by name (one of policy_names()), from its section of `c` and the env's;
/// std::invalid_argument naming the choices for another name.
std::unique_ptr<Policy> make_policy(const std::string& name, const ExperimentConfig& c);

/// A copy with every "auto" field replaced by its value for this config's env.num_agents
/// (map size, spawn radius, d_arr, th_f; the APF's and boids' d_arr and beta_nav follow the env's
/// d_arr).
ExperimentConfig resolved(ExperimentConfig c);

/// A run's recorded config (every "auto" field resolved at its n) with the fields that follow
/// n (env.map_size, env.spawn_radius, env.arrival_distance, env.flock_threshold, apf.arrival_distance,
/// apf.beta_nav, boids.arrival_distance) back to "auto" wherever the recorded value is the one
/// the auto rule gives at the recorded n: evaluating a run at another env.num_agents then
/// scales them as a fresh config would, and at the same n resolves them to the same values.
ExperimentConfig with_n_rules_restored(ExperimentConfig run);

/// Parses a document holding every section (config.json of a run); validates and resolves.
ExperimentConfig experiment_from_json(const Json& doc);

}  // namespace spa
