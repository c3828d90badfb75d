#pragma once
// A sweep: every (algorithm, seed) trained as its own `spa-cli train` child process, each run
// evaluated by an `spa-cli evaluate` child, the APF controller evaluated once, and the results
// pooled over seeds. The same plan either runs here (run_sweep_locally) or is written out as
// Slurm batch scripts (write_slurm_scripts); aggregate_sweep reads whatever either produced.
// One file per concern: sweep_plan.cpp (the manifest, members and packs, the planner),
// sweep_run.cpp (the child processes), sweep_aggregate.cpp (aggregate.csv, results.json,
// marl_eval.json), sweep_slurm.cpp (the batch scripts).
//
// Layout of a sweep directory DIR:
//   sweep.json              the manifest: what the sweep is (arguments), checked on restart
//   runs/<algo>-s<seed>/    one `spa-cli train` run directory each, its evaluation in eval/
//   apf/                    the APF controller's evaluation (metrics.json, episodes.csv)
//   logs/<name>.log         stdout and stderr of every child of that run (train, evaluate)
//   logs/sweep.log          the orchestrator's own log
//   aggregate.csv           one row per algorithm and apf: the seven metrics, mean and std. err.
//   results.json            per algorithm and per run: metrics, runs, evaluation curves
//   marl_eval.json          the same runs in the layout InstaDeep's marl-eval reads

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common.hpp"
#include "spa/core/config_io.hpp"

namespace spa::cli {

/// What a sweep is: everything that changes its results. Restarting a sweep with a manifest that
/// differs from the stored one is refused unless forced.
struct SweepManifest {
  std::vector<std::string> algos;    ///< learner presets, in report order
  std::vector<std::uint64_t> seeds;  ///< run seeds (train.seed)
  std::int64_t episodes = 0;         ///< training episodes; 0 = train.episodes of the config
  int eval_episodes = 2500;          ///< episodes of each final evaluation
  int pack = 1;                      ///< seeds of one algorithm trained together in one process
  ConfigFlags config;                ///< passed to every child; file paths absolute
  /// a sweep directory (absolute) whose run <algo>-s<seed> starts the networks of this sweep's
  /// run of the same name (train --init-from): one stage of a curriculum; empty: none
  std::string init_from;
  std::string spa_cli;               ///< absolute path of the binary (recorded, not compared)
};

Json to_json(const SweepManifest& m);
/// Throws std::invalid_argument naming the file when a field is missing or has the wrong type.
SweepManifest manifest_from_json(const Json& j, const std::string& where);
/// The manifest in `file` (DIR/sweep.json), as manifest_from_json names it.
SweepManifest read_manifest(const std::filesystem::path& file);
/// Empty when both describe the same sweep, else the first difference, e.g.
/// "seeds = [0,1,2] there, [0,1] now". spa_cli is not compared.
std::string manifest_difference(const SweepManifest& stored, const SweepManifest& now);

/// One (algorithm, seed) of the sweep; its run directory is DIR/runs/<name>.
struct SweepMember {
  std::string algo;
  std::uint64_t seed = 0;
  std::string name;  ///< <algo>-s<seed>
};
std::vector<SweepMember> sweep_members(const SweepManifest& m);

/// The sweep's trainings: each algorithm's seeds cut in order into packs of at most m.pack, one
/// `spa-cli train --seeds` process each (one run directory per seed, as a single run's).
struct SweepPack {
  std::string algo;
  std::vector<int> members;  ///< indices into sweep_members(m)
  std::string label;         ///< <algo>-s<seed> for one seed, <algo>-s<a>+<b>+... for several
};
std::vector<SweepPack> sweep_packs(const SweepManifest& m);

/// The resolved config `spa-cli train` builds for a member (the same layering of flags), so that
/// a run directory's config.json can be checked against what the sweep would train now.
/// Throws std::invalid_argument for bad flags: this is how a sweep validates its input.
ExperimentConfig member_config(const SweepManifest& m, const SweepMember& member, int threads);

/// How a sweep runs here.
struct LocalSweepOptions {
  int jobs = 1;             ///< child processes at a time
  int threads_per_run = 1;  ///< --threads of every child
  bool force = false;       ///< retrain runs whose config.json differs from the manifest's
  /// A pack's label (sweep_packs): only that pack's training and its runs' evaluations, one
  /// after the other; no APF evaluation, no aggregate. What a Slurm array task runs.
  std::string member;
};

/// Plans the sweep (skip finished runs, resume checkpointed ones, restart the rest) and runs it.
/// Planning happens before anything is started, so a run whose config.json contradicts the
/// manifest throws std::invalid_argument (unless forced) with nothing started. SIGINT / SIGTERM
/// are forwarded to the children, which are waited for; then Interrupted is thrown. Failed
/// children do not stop the others; at the end the sweep aggregates what it has and throws
/// std::runtime_error listing each failure and its log.
void run_sweep_locally(const SweepManifest& m, const std::filesystem::path& dir,
                       const LocalSweepOptions& opt);

/// Writes DIR/runs.txt, DIR/sweep.sbatch (a job array: `spa-cli sweep --member LABEL` per task,
/// requeueable: Slurm's SIGTERM checkpoints the training, the requeued task resumes it),
/// DIR/aggregate.sbatch (APF evaluation, then `spa-cli sweep --aggregate-only`) and DIR/submit.sh;
/// returns the command that submits them. `max_parallel` > 0 throttles the array ("%J").
/// `force`: the tasks retrain runs whose config.json differs from the manifest's (as a local
/// sweep with --force), else they refuse them.
std::string write_slurm_scripts(const SweepManifest& m, const std::filesystem::path& dir,
                                int max_parallel, int threads_per_run, bool force);

/// Writes DIR/aggregate.csv, DIR/results.json and DIR/marl_eval.json from the evaluations
/// present. Returns the runs (and "apf") that had no usable evaluation; they are listed in
/// results.json as missing.
std::vector<std::string> aggregate_sweep(const SweepManifest& m, const std::filesystem::path& dir);
/// DIR/aggregate.csv as a table for a terminal: a row per algorithm and the reference policy,
/// each metric's mean and (standard error), the error's basis named.
std::string aggregate_table(const std::filesystem::path& dir);

/// The sweep's runs in marl-eval's raw-data layout (docs/sweeps.md, "marl_eval.json"):
/// {"spa-flocking": {"n<agents>-m<obstacles>": {algo: {"run_<k>": {"step_<j>": {"step_count":
/// env steps, metric: [value]}, ..., "absolute_metrics": {metric: [value]}}}}}}, one run_k per
/// run with a usable final evaluation, in the order of the sweep's seeds, one step_j per row of
/// its metrics/eval.csv. The APF controller is left out (no training, no seeds).
struct MarlEvalExport {
  std::string text;                  ///< the JSON document, newline-terminated
  int runs = 0;                      ///< runs exported
  std::vector<std::string> skipped;  ///< runs without a usable evaluation (each warned about)
};
MarlEvalExport marl_eval_export(const SweepManifest& m, const std::filesystem::path& dir);

}  // namespace spa::cli
