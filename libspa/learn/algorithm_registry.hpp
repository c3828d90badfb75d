#pragma once
// The algorithm registry: every name `--algo` takes, as data (BenchMARL's algorithm table): its
// family, the kind of run that trains it, what it is, the flags its preset fixes, and which of
// the config's fields it leaves unread. Torch-free and learner-free, so that a build without the
// learners reads and validates the same documents; the training loops behind each kind live in
// spa::learn (training_run.hpp: make_training_run asks this table which one to build).
//
// A family from outside the tree registers its entry here with a factory of its own
// (register_algorithm); the built-in families (ddpg, bc, ppo) are built by spa::learn.

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace spa {

struct LearnerConfig;
struct TrainConfig;
struct PpoConfig;
class MultiAgentEnv;
class Policy;
class TrainingRun;

/// How a family trains, which decides what a run holds besides its networks.
enum class RunKind {
  kOffPolicy,         ///< one env, a replay buffer, an update every few steps (the DDPG family)
  kOnPolicy,          ///< rollouts of T steps from B envs, then epochs over them (the PPO family)
  kBehaviourCloning,  ///< mu's episodes collected into a buffer, then a regression fit (bc)
  kCustom,            ///< an outside family's own (its make_run says what it holds)
};

/// "off-policy", "on-policy", "behaviour-cloning", "custom".
const char* run_kind_name(RunKind kind);

/// The DDPG family's three flags a preset fixes (learn_config.hpp's enums, as their names).
struct DdpgFlags {
  const char* base;
  const char* critic_target;
  const char* actor_loss;
};

/// What the PPO family's presets differ in.
enum class ValueInput {
  kJoint,  ///< MAPPO: V_i over o_i and every other agent's observation (the set network: o_i's
           ///< neighbours' observations beside their records)
  kOwn,    ///< IPPO: V_i over o_i alone
};

/// Everything a family's factory receives; the configs are valid and the shapes checked.
struct TrainingInputs {
  const LearnerConfig& learner;
  const TrainConfig& train;
  const PpoConfig& ppo;
  const MultiAgentEnv& env;
  const Policy& mu;
};

struct AlgorithmEntry {
  std::string name;     ///< what --algo and learner.algo take
  std::string family;   ///< "ddpg", "bc", "ppo", or an outside family's own
  RunKind kind = RunKind::kOffPolicy;
  std::string summary;  ///< one line for --help and docs
  /// ddpg family: the flags the preset fixes (validate() refuses others); nullopt: none fixed
  /// (custom takes them as given; other families have none)
  std::optional<DdpgFlags> ddpg;
  ValueInput value_input = ValueInput::kJoint;  ///< ppo family only
  /// Fields (as "section.key", or "section.*" for a whole section) this algorithm never reads:
  /// set explicitly, train and sweep name them in a warning.
  std::vector<std::string> unread;
  /// An outside family's run (null for the built-in families, which spa::learn builds): the
  /// TrainingRun subclass that trains it in run_dir.
  std::function<std::unique_ptr<TrainingRun>(const TrainingInputs&, std::filesystem::path run_dir)> make_run;
};

/// Every registered algorithm, built-in ones first in documentation order.
const std::vector<AlgorithmEntry>& algorithms();
/// The entry called `name`; std::invalid_argument "invalid learner.algo = ...: expected one of
/// ..." listing the names otherwise.
const AlgorithmEntry& algorithm_entry(const std::string& name);
/// Whether `name` is registered.
bool has_algorithm(const std::string& name);
/// The registered names, in order ("maddpg | spa-marl | ..." for messages: join them).
std::vector<std::string> algorithm_names();
/// The names of one family, or of one kind of run.
std::vector<std::string> algorithm_names(const std::string& family);
std::vector<std::string> algorithm_names(RunKind kind);
/// Adds an entry (an outside family, or another preset of a built-in one); std::invalid_argument
/// when the name is taken or empty, or an outside family has no make_run.
void register_algorithm(AlgorithmEntry entry);

/// The fields of `explicitly_set` (each "section.key") that `entry` never reads, in their order.
std::vector<std::string> unread_fields(const AlgorithmEntry& entry,
                                       const std::vector<std::string>& explicitly_set);

}  // namespace spa
