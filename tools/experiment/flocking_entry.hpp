#pragma once
// The flocking env's registry entry (SPEC): its section "env" and its policies' sections "apf",
// "boids" and "olfati_saber", the APF controller and the other flocking controllers as priors, the
// reward's reference points (still, crash), the preset "literal".

#include "spa/apf/apf_config.hpp"
#include "spa/boids/boids_policy.hpp"
#include "spa/experiment/env_registry.hpp"
#include "spa/flocking/flocking_config.hpp"
#include "spa/olfati_saber/olfati_saber_policy.hpp"

namespace spa {

struct ExperimentConfig;

struct FlockingSections final : EnvSections {
  FlockingConfig env;
  ApfConfig apf;
  BoidsConfig boids;
  OlfatiSaberConfig olfati_saber;

  std::unique_ptr<EnvSections> clone() const override;
  std::vector<std::string> section_names() const override;
  void write(Json& doc) const override;
  void apply(const std::string& section, const Json& patch) override;
  void validate() const override;
  /// Map size, spawn radius, d_arr, th_f; the APF's and boids' d_arr and beta_nav follow the
  /// env's d_arr.
  void resolve() override;
  /// env.map_size, env.spawn_radius, env.arrival_distance, env.flock_threshold,
  /// apf.arrival_distance, apf.beta_nav and boids.arrival_distance back to "auto" where they
  /// hold the rule's value at the recorded n.
  void restore_n_rules() override;
  void check_learner(const LearnerConfig& learner) const override;
  std::vector<FieldRow> field_rows() const override;
  int num_agents() const override { return env.num_agents; }
  std::unique_ptr<MultiAgentEnv> make_env() const override;
  std::unique_ptr<Policy> make_policy(const std::string& name) const override;
};

/// The flocking sections of `c`; std::invalid_argument naming c's env when it is another (the
/// flocking-only parts: the trajectory figures of plot and report, the flocking tests).
const FlockingSections& flocking(const ExperimentConfig& c);
FlockingSections& flocking(ExperimentConfig& c);

}  // namespace spa
