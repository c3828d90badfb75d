// spa-cli sweep: every (algorithm, seed) trained and evaluated as its own child process, the APF
// controller evaluated once, the results pooled over seeds; here, or as Slurm batch scripts.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <thread>

#include "commands.hpp"
#include "common.hpp"
#include "spa/core/run_dir.hpp"
#include "spa/core/run_paths.hpp"
#include "spa/learn/learn_config.hpp"
#ifdef SPA_HAVE_LEARN
#include "spa/learn/network_backend.hpp"
#endif
#include "sweep.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

namespace {

struct SweepOptions {
  std::vector<std::string> algos;
  std::vector<std::string> seeds;  ///< parsed here, so that "-1" or "x" get our message
  std::int64_t episodes = 0;       ///< 0: train.episodes of the config
  int eval_episodes = 2500;
  int pack = 0;                    ///< 0 (flag absent): all seeds of an algorithm in one pack
  int jobs = 0;                    ///< 0 (flag absent): cores / threads_per_run
  bool jobs_given = false;
  int threads_per_run = 1;
  ConfigFlags config;
  std::string init_from;           ///< a sweep directory whose runs start this one's networks
  std::string out = "sweep";
  std::string emit;                ///< empty: run here; "slurm": write batch scripts
  bool aggregate_only = false;
  std::string member;              ///< a pack's label: that pack alone (a Slurm array task)
  bool force = false;
  std::vector<std::string> plan_flags_given;  ///< flags that --aggregate-only takes from the manifest
};

std::uint64_t parse_seed(const std::string& s) {
  const bool digits = !s.empty() && s.size() <= 19 && s.find_first_not_of("0123456789") == std::string::npos;
  if (!digits)
    throw std::invalid_argument("invalid --seeds entry '" + s + "': expected a non-negative integer");
  return std::stoull(s);
}

SweepManifest manifest_from_options(const SweepOptions& opt) {
  SweepManifest m;
  if (opt.algos.empty()) throw std::invalid_argument("--algos is required: a comma-separated list of algorithms");
  for (const auto& a : opt.algos) {
    if (!has_algorithm(a))
      throw std::invalid_argument("invalid --algos entry '" + a + "': expected one of " + join(algorithm_names(), ", "));
    if (std::find(m.algos.begin(), m.algos.end(), a) != m.algos.end())
      throw std::invalid_argument("--algos names '" + a + "' twice");
    m.algos.push_back(a);
  }
  for (const auto& s : opt.seeds) {
    const std::uint64_t seed = parse_seed(s);
    if (std::find(m.seeds.begin(), m.seeds.end(), seed) != m.seeds.end())
      throw std::invalid_argument("--seeds names " + s + " twice");
    m.seeds.push_back(seed);
  }
  if (m.seeds.empty()) throw std::invalid_argument("--seeds is empty: expected a comma-separated list of seeds");
  require(opt.episodes >= 0, "--episodes", opt.episodes, ">= 1 (or 0 for train.episodes of the config)");
  require(opt.eval_episodes >= 1, "--eval-episodes", opt.eval_episodes, ">= 1");
  for (const auto& o : opt.config.overrides) {
    const std::string key = o.substr(0, o.find('='));
    if (key == "learner.algo" || key == "train.seed")
      throw std::invalid_argument("--set " + o + ": a sweep sets " + key + " per run; use --algos / --seeds");
  }
  require(opt.pack >= 0, "--pack", opt.pack, ">= 1 seeds per process (1: every run alone)");
  m.episodes = opt.episodes;
  m.eval_episodes = opt.eval_episodes;
  m.pack = opt.pack > 0 ? opt.pack : static_cast<int>(m.seeds.size());
  m.config = opt.config;
  // children (and Slurm nodes) may run elsewhere than the current directory
  if (!m.config.config_file.empty()) m.config.config_file = fs::absolute(m.config.config_file).string();
  if (!m.config.env_config_file.empty())
    m.config.env_config_file = fs::absolute(m.config.env_config_file).string();
  m.spa_cli = self_path();
  if (!opt.init_from.empty()) {
    validate_user_path(opt.init_from, "--init-from");
    m.init_from = fs::absolute(opt.init_from).lexically_normal().string();
    // every run's source up front, so that a missing one is a usage error before anything is
    // written; its shapes are checked by the train child before it writes its run
    for (const auto& member : sweep_members(m)) {
      const fs::path ckpt = RunDir(fs::path(m.init_from) / "runs" / member.name).latest_checkpoint();
      if (!fs::exists(ckpt))
        throw std::invalid_argument("--init-from " + opt.init_from + ": no run " + member.name +
                                    " to start from (expected a sweep directory with '" + ckpt.string() +
                                    "')");
    }
  }
  return m;
}

/// Every child's flags, resolved once here so that a bad key or value is a usage error before
/// anything is written, not a failure of each child.
void validate_children(const SweepManifest& m, int threads) {
  for (const auto& member : sweep_members(m)) {
    [[maybe_unused]] const ExperimentConfig cfg = member_config(m, member, threads);
#ifdef SPA_HAVE_LEARN
    network_backend(cfg.learner.backend);  // one this build has, as train checks
#endif
  }
  ConfigFlags apf = m.config;
  apf.overrides.push_back("eval.episodes=" + std::to_string(m.eval_episodes));
  load_experiment(apf);
}

/// Refuses a sweep directory whose manifest describes another sweep, unless forced.
void check_manifest(const fs::path& dir, const SweepManifest& m, bool force) {
  validate_user_path(dir.string(), "--out");
  const fs::path file = dir / "sweep.json";
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw std::invalid_argument("--out '" + dir.string() + "' exists and is not a directory");
  if (!fs::exists(file)) {
    // --force replaces what a sweep made; a folder without a manifest is somebody else's
    if (force && fs::is_directory(dir) && !fs::is_empty(dir)) {
      std::vector<std::string> there;
      for (const auto& e : fs::directory_iterator(dir)) there.push_back(e.path().filename().string());
      std::sort(there.begin(), there.end());
      throw std::invalid_argument("--force: --out '" + printable(dir.string()) +
                                  "' is not a sweep directory (no sweep.json) and is not empty: it holds " +
                                  list_entries(there) +
                                  "; nothing was replaced (choose another --out)");
    }
    return;
  }
  const SweepManifest stored = read_manifest(file);
  const std::string diff = manifest_difference(stored, m);
  if (!diff.empty()) {
    if (!force)
      throw std::invalid_argument("'" + file.string() + "' was written for another sweep (" + diff +
                                  "); restart it with the same arguments, choose another --out, or pass --force");
    spdlog::warn("--force: replacing the manifest of another sweep ({})", diff);
  }
  if (stored.spa_cli != m.spa_cli)
    spdlog::warn("the sweep was started by {}; continuing with {}", stored.spa_cli, m.spa_cli);
}

void run_aggregate_only(const SweepOptions& opt) {
  if (!opt.plan_flags_given.empty())
    throw std::invalid_argument("--aggregate-only reads the sweep from DIR/sweep.json; drop " +
                                opt.plan_flags_given.front());
  const fs::path dir(opt.out);
  const fs::path file = dir / "sweep.json";
  if (!fs::exists(file))
    throw std::invalid_argument("--aggregate-only: no sweep manifest '" + file.string() + "'");
  const SweepManifest m = read_manifest(file);
  const auto missing = aggregate_sweep(m, dir);
  std::fputs(("wrote " + (dir / "aggregate.csv").string() + ", " + (dir / "results.json").string() + " and " +
              (dir / "marl_eval.json").string() + "\n")
                 .c_str(),
             stdout);
  std::fputs(aggregate_table(dir).c_str(), stdout);
  if (!missing.empty()) {
    std::string names;
    for (const auto& n : missing) names += (names.empty() ? "" : ", ") + n;
    throw std::runtime_error("the aggregate lacks " + std::to_string(missing.size()) + " evaluation(s): " + names);
  }
}

/// The sweep in DIR/sweep.json, restricted to one pack (what each Slurm array task runs).
void run_member(const SweepOptions& opt) {
  for (const auto& flag : opt.plan_flags_given)
    if (flag != "--threads-per-run" && flag != "--force")
      throw std::invalid_argument("--member reads the sweep from DIR/sweep.json; drop " + flag);
  require(opt.threads_per_run >= 1, "--threads-per-run", opt.threads_per_run, ">= 1");
  const fs::path dir(opt.out);
  const fs::path file = dir / "sweep.json";
  if (!fs::exists(file)) throw std::invalid_argument("--member: no sweep manifest '" + file.string() + "'");
  const SweepManifest m = read_manifest(file);
  LocalSweepOptions local;
  local.threads_per_run = opt.threads_per_run;
  local.force = opt.force;
  local.member = opt.member;
  run_sweep_locally(m, dir, local);
}

void run_sweep(const SweepOptions& opt) {
  if (opt.aggregate_only && !opt.member.empty())
    throw std::invalid_argument("--member and --aggregate-only exclude each other");
  if (opt.aggregate_only) {
    run_aggregate_only(opt);
    return;
  }
  // every other form trains, here or through scripts that call this binary
  if (!kHaveLearner) no_learner(opt.member.empty() ? "sweep (its runs' training)" : "sweep --member");
  if (!opt.member.empty()) {
    run_member(opt);
    return;
  }
  require(opt.emit.empty() || opt.emit == "slurm", "--emit", opt.emit, "slurm");
  require(opt.threads_per_run >= 1, "--threads-per-run", opt.threads_per_run, ">= 1");
  if (opt.jobs_given) require(opt.jobs >= 1, "--jobs", opt.jobs, ">= 1");
  const SweepManifest m = manifest_from_options(opt);
  for (const auto& algo : m.algos) warn_unread_fields(algo, opt.config);
  validate_children(m, opt.threads_per_run);
  const fs::path dir(opt.out);
  check_manifest(dir, m, opt.force);

  if (opt.emit == "slurm") {
    const std::string submit = write_slurm_scripts(m, dir, opt.jobs_given ? opt.jobs : 0, opt.threads_per_run, opt.force);
    spdlog::info("wrote {}/sweep.sbatch ({} array tasks), aggregate.sbatch and submit.sh",
                 fs::absolute(dir).lexically_normal().string(), sweep_packs(m).size());
    std::fputs(("submit with: " + submit + "\n").c_str(), stdout);
    return;
  }
  LocalSweepOptions local;
  local.threads_per_run = opt.threads_per_run;
  local.force = opt.force;
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  local.jobs = opt.jobs_given ? opt.jobs : std::max(1, cores / opt.threads_per_run);
  run_sweep_locally(m, dir, local);
}

}  // namespace

void setup_sweep(CLI::App& app) {
  auto opt = std::make_shared<SweepOptions>();
  auto* cmd = app.add_subcommand("sweep", "train and evaluate every (algorithm, seed), pool the results over seeds");
  std::vector<CLI::Option*> plan;
  plan.push_back(cmd->add_option("--algos", opt->algos, "comma-separated algorithms, from: " + join(algorithm_names(), ","))
                     ->delimiter(','));
  plan.push_back(cmd->add_option("--seeds", opt->seeds, "comma-separated run seeds, e.g. 0,1,2")->delimiter(','));
  plan.push_back(cmd->add_option("--episodes", opt->episodes,
                                 "training episodes of every run (default: train.episodes, " +
                                     per_env_help([](const ExperimentConfig& c) { return std::to_string(c.train.episodes); }) + ")"));
  plan.push_back(cmd->add_option("--eval-episodes", opt->eval_episodes,
                                 "episodes of each run's final evaluation and of the reference policy's (the env's "
                                 "first prior: " + per_env_help([](const ExperimentConfig& c) { return c.entry().priors.front(); }) + ")")
                     ->capture_default_str());
  plan.push_back(cmd->add_option("--pack", opt->pack,
                                 "seeds of one algorithm trained together in one process (" + program_name() + " train "
                                 "--seeds); 1 trains every run alone (default: all of --seeds)"));
  auto* jobs = cmd->add_option("--jobs", opt->jobs,
                               "child processes at a time (default: cores / --threads-per-run); with "
                               "--emit slurm, the array's limit of tasks at a time (default: none)");
  plan.push_back(jobs);
  plan.push_back(cmd->add_option("--threads-per-run", opt->threads_per_run,
                                 "--threads of every train and evaluate child (Slurm: --cpus-per-task)")
                     ->capture_default_str());
  add_config_flags(*cmd, opt->config);
  for (const char* name : {"--env", "--preset", "--config", "--env-config", "--set"}) plan.push_back(cmd->get_option(name));
  plan.push_back(cmd->add_option("--init-from", opt->init_from,
                                 "a sweep directory: each run <algo>-s<seed> starts its networks from that "
                                 "sweep's run of the same name (train --init-from), e.g. the set network "
                                 "trained at fewer agents: one stage of a curriculum over n")
                     ->check(path_flag()));
  cmd->add_option("--out", opt->out,
                  "the sweep directory (runs/, logs/, the reference policy's evaluation in a directory of its name "
                  "(apf/ for flocking), aggregate.csv, results.json)")
      ->check(path_flag())
      ->capture_default_str();
  plan.push_back(cmd->add_option("--emit", opt->emit,
                                 "slurm: write sweep.sbatch, aggregate.sbatch and submit.sh instead of running"));
  cmd->add_flag("--aggregate-only", opt->aggregate_only,
                "only pool the evaluations present in --out, as its sweep.json describes");
  cmd->add_option("--member", opt->member,
                  "only this pack of --out's sweep (a label of runs.txt, e.g. spa-marl-s0+1): train, "
                  "resume or skip it and evaluate its runs, as the whole sweep would; what each Slurm "
                  "array task runs");
  plan.push_back(cmd->add_flag("--force", opt->force,
                               "continue a sweep directory written for other arguments, retraining the runs "
                               "whose configuration differs"));
  cmd->callback([opt, jobs, plan]() {
    opt->jobs_given = jobs->count() > 0;
    opt->plan_flags_given.clear();
    for (const auto* o : plan)
      if (o->count() > 0) opt->plan_flags_given.push_back(o->get_name());
    run_sweep(*opt);
  });
}

}  // namespace spa::cli
