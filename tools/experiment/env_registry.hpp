#pragma once
// The environments an experiment can name (the document's "env_name", spa-cli's --env): for each,
// its config sections, how to build the env and its built-in policies, which of those are priors
// (train.prior), its presets and its evaluation table. The experiment document, spa-cli and the
// Python package reach an env only through an entry here, so adding one is a folder under
// environments/ (and policies/) plus one entry (docs/envs.md). torch-free.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"
#include "spa/core/multi_agent_env.hpp"
#include "spa/core/policy.hpp"
#include "spa/core/types.hpp"

namespace spa {

struct LearnerConfig;

/// One environment's sections of the experiment document: its own ("env") and those of the
/// policies that fly it (flocking's "apf", "boids", "olfati_saber"), behind one interface so that
/// the document itself knows no env.
class EnvSections {
 public:
  virtual ~EnvSections() = default;
  virtual std::unique_ptr<EnvSections> clone() const = 0;

  /// The sections this env owns, "env" first.
  virtual std::vector<std::string> section_names() const = 0;
  /// Writes every owned section into `doc` (doc[name] = ...).
  virtual void write(Json& doc) const = 0;
  /// Applies the keys present in one owned section; an unknown key throws std::invalid_argument
  /// naming it. Does not validate.
  virtual void apply(const std::string& section, const Json& patch) = 0;
  /// Throws std::invalid_argument naming the field, its value and what is allowed.
  virtual void validate() const = 0;
  /// Replaces every "auto" field by the value its rule gives (config.json records the values a
  /// run used).
  virtual void resolve() {}
  /// After resolve(), the fields whose rule follows the number of agents back to "auto" wherever
  /// they hold the rule's value at the recorded n, so that a run flown at another n scales them.
  virtual void restore_n_rules() {}
  /// Checks across this env's sections and the learner's (std::invalid_argument).
  virtual void check_learner(const LearnerConfig& learner) const { (void)learner; }

  /// The reference table's rows of every owned section (spa-cli config --fields,
  /// docs/config.md), these values as the defaults. An env that declares none (examples/custom_env)
  /// gets a row per key of write(), its value and "(no help declared by the env)".
  virtual std::vector<FieldRow> field_rows() const;

  virtual int num_agents() const = 0;
  virtual std::unique_ptr<MultiAgentEnv> make_env() const = 0;
  /// One of the entry's policies by name (the caller has checked the name).
  virtual std::unique_ptr<Policy> make_policy(const std::string& name) const = 0;
};

/// One episode as `render` draws it.
struct RenderedEpisode {
  std::string svg;      ///< the picture
  Json trace;           ///< the scenario and every step
  std::string outcome;  ///< the outcome's name
  int length = 0;       ///< steps
};

/// An environment as the experiment knows it.
struct EnvEntry {
  std::string name;     ///< --env's value and the document's "env_name" ("flocking")
  std::string summary;  ///< one line for help texts
  /// The env's sections at their defaults.
  std::function<std::unique_ptr<EnvSections>()> defaults;
  /// A patch over the generic sections' defaults for this env (say train.prior, train.episodes);
  /// empty: none.
  Json default_patch = Json::object();
  /// evaluate --policy's choices, in documentation order: the priors first.
  std::vector<std::string> policies;
  /// train.prior's choices (a subset of policies); the first is a sweep's reference policy.
  std::vector<std::string> priors;
  /// How figures and tables name the reference policy (priors.front()): "APF controller" for
  /// flocking; empty: "<name> policy".
  std::string reference_label;
  /// A line per policy for --policy's help, in the order of `policies`.
  std::vector<std::string> policy_help;
  /// The outcomes, info and metrics every env of this entry reports.
  std::function<const EpisodeSpec&()> episode_spec;
  /// Named patches over the defaults (--preset), with a line of help each.
  std::vector<std::pair<std::string, Json>> presets;
  std::vector<std::string> preset_help;
  /// One episode of `policy` from `seed`, drawn (spa-cli render); empty where the env has no
  /// picture, and render refuses it naming the envs that have one.
  std::function<RenderedEpisode(const EnvSections& env, Policy& policy, std::uint64_t seed,
                                const std::string& title)>
      render;
  /// How an action in [-1, 1]^act_dim moves an agent, in a sentence or two, for a reader of an
  /// exported actor (the ONNX model's metadata "action_mapping"); empty: the box only.
  std::function<std::string(const EnvSections& env)> action_mapping;
};

/// One row of an entry's table of hand-written policies: its name, its line of --policy help,
/// whether it is one of train.prior's choices, and how it is built from the entry's sections.
template <class Sections>
struct PolicyRow {
  const char* name;
  const char* help;
  bool prior;
  std::unique_ptr<Policy> (*make)(const Sections& sections);
};

/// entry.policies, policy_help and priors from the rows, in their order (the first prior is the
/// env's reference policy).
template <class Sections, std::size_t N>
void add_policies(EnvEntry& entry, const PolicyRow<Sections> (&rows)[N]) {
  for (const auto& row : rows) {
    entry.policies.emplace_back(row.name);
    entry.policy_help.emplace_back(row.help);
    if (row.prior) entry.priors.emplace_back(row.name);
  }
}

/// The row called `name` built from `sections` (EnvSections::make_policy; the caller has
/// checked the name); std::invalid_argument naming the env otherwise.
template <class Sections, std::size_t N>
std::unique_ptr<Policy> make_policy_from(const PolicyRow<Sections> (&rows)[N], const Sections& sections,
                                         const std::string& env_name, const std::string& name) {
  for (const auto& row : rows)
    if (name == row.name) return row.make(sections);
  throw std::invalid_argument("the " + env_name + " env has no policy '" + name + "'");
}

/// Adds an entry (for an env defined outside this tree); std::invalid_argument for a name taken.
void register_env(EnvEntry entry);
/// The entries, the built-in ones first (flocking, mpe-spread), then those registered.
const std::vector<EnvEntry>& env_entries();
/// The entry called `name`; std::invalid_argument "invalid --env = NAME: expected flocking | ...".
const EnvEntry& env_entry(const std::string& name);
/// Every entry's name, in order.
std::vector<std::string> env_names();
/// The env a document names when it names none (documents older than the registry).
inline const char* default_env_name() { return "flocking"; }

/// The reference policy's name in figures and tables (EnvEntry::reference_label).
std::string reference_label(const EnvEntry& entry);
/// The metric that counts the spec's success outcome (flocking: success_rate), or its first
/// metric when none does; the metric of the mean return (flocking: reward), or its second.
std::string success_metric_name(const EpisodeSpec& spec);
std::string return_metric_name(const EpisodeSpec& spec);

/// entry.action_mapping(env), or a sentence naming the box where the entry has none.
std::string action_mapping(const EnvEntry& entry, const EnvSections& env);

/// The entry's policies or priors as "a, b or c", for messages.
std::string choice_list(const std::vector<std::string>& names);

}  // namespace spa
