#pragma once
// Pieces several subcommands share: building a policy by name, preparing output locations so
// that nothing is overwritten by accident, and adding the shared config flags.

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "spa/core/policy.hpp"
#include "spa/experiment/experiment.hpp"

namespace spa::cli {

/// Whether this spa-cli has the learners (built with SPA_BUILD_LEARN, i.e. with LibTorch).
#ifdef SPA_HAVE_LEARN
constexpr bool kHaveLearner = true;
#else
constexpr bool kHaveLearner = false;
#endif

/// Throws std::invalid_argument: `what` needs the learners, which this build does not have.
[[noreturn]] void no_learner(const std::string& what);

/// A word for a POSIX shell: as is when it has only safe characters, else single-quoted (the
/// command lines in command.txt, the sweep's logs and Slurm scripts).
std::string shell_quote(const std::string& word);
/// Each word shell_quote()d and preceded by a space: the arguments to append to a command.
std::string join_quoted(const std::vector<std::string>& words);
/// The words with `separator` between them: "a | b | c" for help texts, "a, b, c" for messages.
std::string join(const std::vector<std::string>& words, const std::string& separator);

/// A metric's name as a figure's label: "success_rate" -> "Success rate".
std::string metric_label(const std::string& metric);
/// ASCII lower case.
std::string lowercase(std::string text);

/// The absolute path of this binary (/proc/self/exe resolved; that name itself if it cannot be).
std::string self_path();
/// This binary's file name, as its help, version and hints call it: spa-cli, or a program of
/// one's own over spa::cli::run (examples/custom_env's rendezvous-cli).
const std::string& program_name();

/// Flags every config-reading subcommand takes.
struct ConfigFlags {
  std::string env;                     ///< --env: the registry's env (empty: the file's or flocking)
  std::string preset;                  ///< --preset: a named patch over the defaults
  std::string config_file;             ///< --config: a JSON file with any of the sections
  std::string env_config_file;         ///< --env-config: a JSON file with env fields only
  std::vector<std::string> overrides;  ///< --set key=value, repeatable
};

void add_config_flags(CLI::App& cmd, ConfigFlags& flags);

/// The check of every path flag (--out, --run, --runs-dir, --resume): not empty, no NUL byte. An
/// empty --out would otherwise mean the default, and an empty --runs-dir the working directory.
const CLI::Validator& path_flag();
/// The experiment the flags describe over `base` (the defaults of --env's env, or a run's config:
/// then base_is_run, and an --env naming another env is refused).
ExperimentConfig load_experiment(const ConfigFlags& flags, ExperimentConfig base = {}, bool base_is_run = false);
/// The "section.key" of every field the flags set explicitly: each --set, and every key of the
/// --config file's sections.
std::vector<std::string> explicit_keys(const ConfigFlags& flags);
/// One warning line naming the fields set explicitly that `algo` never reads (the registry's
/// AlgorithmEntry::unread), so that none is silently ignored; nothing when there is none.
void warn_unread_fields(const std::string& algo, const ConfigFlags& flags);
/// --policy's help: every env's built-in policies.
std::string policy_help();
/// A default as every registered env has it, for help texts: "env flocking: 200000; env
/// mpe-spread: 30000" (`value` reads it from the env's default experiment).
std::string per_env_help(const std::function<std::string(const ExperimentConfig&)>& value);

/// Where a policy comes from: a built-in name ("apf") or a training run directory.
struct PolicySource {
  std::string name;  ///< empty: the env's first prior (apf for flocking)
  std::string run_dir;
  std::string checkpoint = "latest";
};

void add_policy_flags(CLI::App& cmd, PolicySource& source);

/// A policy and the experiment config it runs under. For a run, the run's config.json is the
/// base and the flags override it (usually only eval.* and env.* make sense).
struct LoadedPolicy {
  ExperimentConfig config;
  std::unique_ptr<Policy> policy;
  std::string label;
};
LoadedPolicy load_policy(const PolicySource& source, const ConfigFlags& flags);
/// The file load_trained_policy reads for source.checkpoint: RUN itself for "latest" (its
/// checkpoints/latest.ckpt), else RUN/checkpoints/NAME or the path as given. Throws
/// std::invalid_argument when neither exists.
std::filesystem::path checkpoint_path(const PolicySource& source);

/// Refuses (std::invalid_argument) a checkpoint of a run of another env than `env_name` (train
/// --init-from): the run's config.json beside it (RUN, or RUN/checkpoints/X.ckpt) names the
/// env, so that the refusal says "another env" rather than a tensor's shape. A checkpoint
/// outside a run directory is left to the shapes' check.
void refuse_checkpoint_of_other_env(const std::string& flag, const std::filesystem::path& checkpoint,
                                    const std::string& env_name);

/// Refuses (std::invalid_argument) if any of `files` exists in `dir` and !force; creates `dir`.
void prepare_output_dir(const std::filesystem::path& dir, const std::vector<std::string>& files,
                        bool force);

/// Refuses (std::invalid_argument) if `file` exists and !force; creates its parent directory.
void prepare_output_file(const std::filesystem::path& file, bool force);

}  // namespace spa::cli
