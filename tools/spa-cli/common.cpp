#include "common.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "spa/core/run_dir.hpp"
#include "spa/core/run_paths.hpp"
#include "spa/experiment/best_checkpoint.hpp"
#ifdef SPA_HAVE_LEARN
#include "spa/learn/trained_policy.hpp"
#endif

namespace spa::cli {

namespace fs = std::filesystem;

void no_learner(const std::string& what) {
  throw std::invalid_argument(what + " needs the learners, and this " + program_name() + " was built without them "
                              "(SPA_BUILD_LEARN=OFF); evaluate --policy, render --policy, "
                              "config, plot, sweep --aggregate-only and export --marl-eval work here");
}

std::string shell_quote(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                             "0123456789_-+./=:,@%") == std::string::npos;
  if (plain) return word;
  std::string q = "'";
  for (char ch : word) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

std::string join_quoted(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += " " + shell_quote(w);
  return s;
}

std::string join(const std::vector<std::string>& words, const std::string& separator) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : separator) + w;
  return s;
}

std::string metric_label(const std::string& metric) {
  std::string label = metric;
  std::replace(label.begin(), label.end(), '_', ' ');
  if (!label.empty() && label[0] >= 'a' && label[0] <= 'z') label[0] = static_cast<char>(label[0] - 'a' + 'A');
  return label;
}

std::string lowercase(std::string text) {
  for (auto& ch : text)
    if (ch >= 'A' && ch <= 'Z') ch = static_cast<char>(ch - 'A' + 'a');
  return text;
}

std::string self_path() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : p.string();
}

const std::string& program_name() {
  // computed once: the binary does not change while it runs
  static const std::string name = [] {
    const std::string file = fs::path(self_path()).filename().string();
    return file.empty() || file == "exe" ? std::string("spa-cli") : file;
  }();
  return name;
}

void add_config_flags(CLI::App& cmd, ConfigFlags& flags) {
  cmd.add_option("--env", flags.env,
                 "the environment: " + join(env_names(), " | ") +
                     " (default: the config file's env_name, else flocking; docs/envs.md)")
      // an empty --env would otherwise be no --env at all, i.e. flocking
      ->check(CLI::Validator(
          [](std::string& value) -> std::string {
            return value.empty() ? "expected one of " + join(env_names(), " | ") + ", got ''" : "";
          },
          "ENV"));
  cmd.add_option("--preset", flags.preset,
                 "a named configuration applied over the defaults, before --config and --set: " + preset_help());
  cmd.add_option("--config", flags.config_file,
                 "JSON file overriding defaults (env_name and sections env, apf, eval, ...; see `config --print-defaults`)");
  cmd.add_option("--env-config", flags.env_config_file, "JSON file overriding env fields only");
  cmd.add_option("--set", flags.overrides, "override one field, e.g. --set env.num_obstacles=5 (repeatable)")
      ->take_all();
}

ExperimentConfig load_experiment(const ConfigFlags& flags, ExperimentConfig base, bool base_is_run) {
  std::optional<fs::path> file, env_file;
  if (!flags.config_file.empty()) file = flags.config_file;
  if (!flags.env_config_file.empty()) env_file = flags.env_config_file;
  return load_experiment(file, flags.overrides, env_file, std::move(base), flags.preset, flags.env, base_is_run);
}

std::vector<std::string> explicit_keys(const ConfigFlags& flags) {
  std::vector<std::string> keys;
  for (const auto& o : flags.overrides) keys.push_back(o.substr(0, o.find('=')));
  if (!flags.config_file.empty()) {
    const Json doc = read_json_file(flags.config_file);
    if (doc.is_object())
      for (const auto& section : doc.items())
        if (section.value().is_object())
          for (const auto& field : section.value().items()) keys.push_back(section.key() + "." + field.key());
  }
  return keys;
}

void warn_unread_fields(const std::string& algo, const ConfigFlags& flags) {
  if (!has_algorithm(algo)) return;
  const auto unread = unread_fields(algorithm_entry(algo), explicit_keys(flags));
  if (!unread.empty())
    spdlog::warn("{} does not read {} (set explicitly; the {} family has no use for {})", algo, join(unread, ", "),
                 algorithm_entry(algo).family, unread.size() == 1 ? "it" : "them");
}

std::string policy_help() {
  std::string help;
  for (const auto& e : env_entries())
    help += (help.empty() ? "" : "; ") + std::string("env ") + e.name + ": " + join(e.policy_help, ", ");
  return help;
}

std::string per_env_help(const std::function<std::string(const ExperimentConfig&)>& value) {
  std::string help;
  for (const auto& e : env_entries()) help += (help.empty() ? "" : "; ") + std::string("env ") + e.name + ": " + value(ExperimentConfig(e.name));
  return help;
}

void add_policy_flags(CLI::App& cmd, PolicySource& source) {
  cmd.add_option("--policy", source.name,
                 "built-in policy (default: the env's first prior, apf for flocking): " + policy_help());
  cmd.add_option("--run", source.run_dir, "a training run directory: its trained actors act (instead of --policy)")
      ->check(path_flag());
  cmd.add_option("--checkpoint", source.checkpoint,
                 "with --run: 'latest', 'best' (of the checkpoints with a periodic evaluation, the one that "
                 "scored highest on it), or a checkpoint file name in RUN/checkpoints (episode_NNNNNNNNN.ckpt, ...) or a path")
      ->capture_default_str();
}

fs::path checkpoint_path(const PolicySource& source) {
  const fs::path run(source.run_dir);
  if (source.checkpoint == "latest") return run;
  if (source.checkpoint == "best") {
    const BestCheckpoint best = best_checkpoint(run);
    spdlog::info("--checkpoint best: {} ({} {:.4g}, {} {:.4g} on the periodic evaluation; {} checkpoint(s) compared)",
                 best.file.filename().string(), best.success_metric, best.success, best.return_metric, best.ret,
                 best.compared);
    return best.file;
  }
  const fs::path in_run = RunDir(run).checkpoint(source.checkpoint);
  const fs::path ckpt = fs::exists(in_run) ? in_run : fs::path(source.checkpoint);
  if (!fs::exists(ckpt))
    throw std::invalid_argument("invalid --checkpoint = " + source.checkpoint + ": no such file in " +
                                RunDir(run).checkpoints().string());
  return ckpt;
}

namespace {

/// The flags a run is flown with: a --set learner.backend=... left out, said so, because the
/// trained actors always run natively (ActorPolicy) and the learner section is not used; applied,
/// it would be checked against the run's network (attention under native is refused) for nothing.
ConfigFlags flags_for_flying(ConfigFlags flags) {
  const std::string key = "learner.backend=";
  auto& o = flags.overrides;
  for (auto it = o.begin(); it != o.end();) {
    if (it->rfind(key, 0) != 0) {
      ++it;
      continue;
    }
    spdlog::info("--set {}: left out; a run's actors always fly on the native runtime, whichever backend trained them", *it);
    it = o.erase(it);
  }
  return flags;
}

}  // namespace

LoadedPolicy load_policy(const PolicySource& source, const ConfigFlags& flags) {
  LoadedPolicy loaded;
  if (!source.run_dir.empty()) {
    if (!source.name.empty())
      throw std::invalid_argument("--policy " + source.name + " and --run " + source.run_dir +
                                  " name two policies; give one (--run evaluates the run's trained actors)");
    const fs::path run(source.run_dir);
    if (!fs::exists(RunDir(run).config()))
      throw std::invalid_argument("--run " + source.run_dir + ": not a run directory (no config.json)");
    // the run's own config is the base, so the env matches the one it was trained on
    // the fields that followed n in the run follow a --set env.num_agents here
    loaded.config = load_experiment(flags_for_flying(flags), run_config_from_file(RunDir(run).config()), true);
    fs::path checkpoint;
#ifdef SPA_HAVE_LEARN
    const auto env = make_env(loaded.config);
    checkpoint = checkpoint_path(source);
    loaded.policy = load_trained_policy(checkpoint, env.get());
#else
    no_learner("--run " + source.run_dir + " (a trained policy)");
#endif
    // the run's own name (its directory), and the snapshot when it is not the latest
    fs::path name = fs::absolute(run).lexically_normal();
    if (name.filename().empty()) name = name.parent_path();
    loaded.label = name.filename().string() +
                   (source.checkpoint == "latest" ? "" : "@" + checkpoint.filename().string());
    return loaded;
  }
  loaded.config = load_experiment(flags);
  const std::string name = source.name.empty() ? loaded.config.entry().priors.front() : source.name;
  const auto& names = policy_names(loaded.config);
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string owner;
    for (const auto& e : env_entries())
      if (owner.empty() && std::find(e.policies.begin(), e.policies.end(), name) != e.policies.end()) owner = e.name;
    throw std::invalid_argument(
        "invalid --policy = " + name + ": expected " + choice_list(names) +
        (loaded.config.env_name() == default_env_name() ? "" : " (the policies of env " + loaded.config.env_name() + ")") +
        " (or --run DIR)" + (owner.empty() ? "" : "; " + name + " flies env " + owner + " (--env " + owner + ")"));
  }
  loaded.policy = make_policy(name, loaded.config);
  loaded.label = name;
  return loaded;
}

const CLI::Validator& path_flag() {
  static const CLI::Validator v(
      [](std::string& value) -> std::string {
        if (value.empty()) return "expected a path, got ''";
        if (value.find('\0') != std::string::npos) return "expected a path without a NUL byte";
        return "";
      },
      "PATH");
  return v;
}

void refuse_checkpoint_of_other_env(const std::string& flag, const fs::path& checkpoint, const std::string& env_name) {
  const fs::path dir = checkpoint.parent_path();
  const fs::path run = dir.filename() == "checkpoints" ? dir.parent_path() : fs::path();
  if (run.empty() || !fs::is_regular_file(RunDir(run).config())) return;
  const std::string there = env_name_of(read_json_file(RunDir(run).config()));
  if (there != env_name)
    throw std::invalid_argument(flag + " " + run.string() + ": a run of env " + there + ", and this run's env is " +
                                env_name + "; networks start only from a run of the same env");
}

void prepare_output_dir(const fs::path& dir, const std::vector<std::string>& files, bool force) {
  validate_user_path(dir.string(), "--out");
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw std::invalid_argument("output '" + printable(dir.string()) + "' exists and is not a directory");
  for (const auto& f : files) {
    const auto st = fs::symlink_status(dir / f);
    if (!fs::exists(st)) continue;
    // --force replaces a file, never a folder (or what a link points at) that happens to share its name
    if (!fs::is_regular_file(st))
      throw std::invalid_argument("'" + printable((dir / f).string()) +
                                  "' exists and is not a file (a folder or a link); choose another --out");
    if (!force)
      throw std::invalid_argument("'" + printable((dir / f).string()) +
                                  "' already exists; choose another --out or pass --force");
  }
  fs::create_directories(dir);
}

void prepare_output_file(const fs::path& file, bool force) {
  validate_user_path(file.string(), "--out");
  const auto st = fs::symlink_status(file);
  if (fs::is_directory(fs::status(file)) || file.filename().empty() || file.filename() == "." ||
      file.filename() == "..")
    throw std::invalid_argument("output '" + printable(file.string()) + "' is a directory; expected a file path");
  if (fs::exists(st) && !fs::is_regular_file(st) && !fs::is_symlink(st))
    throw std::invalid_argument("output '" + printable(file.string()) + "' exists and is not a regular file");
  if (!force && fs::exists(st))
    throw std::invalid_argument("'" + printable(file.string()) + "' already exists; choose another path or pass --force");
  if (!file.has_parent_path()) return;
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec)
    throw std::runtime_error("cannot write '" + printable(file.string()) + "': cannot create its directory '" +
                             printable(file.parent_path().string()) + "' (" + ec.message() + ")");
}

}  // namespace spa::cli
