#pragma once
// What the sweep's files share besides sweep.hpp: the manifest on disk, a run directory's state,
// the child processes as tasks, and the plan of a local sweep. sweep_plan.cpp defines them;
// sweep_run.cpp runs a plan, sweep_aggregate.cpp and sweep_slurm.cpp read and write the rest.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "spa/core/evaluator.hpp"
#include "sweep.hpp"

namespace spa::cli {

/// Creates DIR/logs and DIR/runs and writes DIR/sweep.json: the manifest and when it was written.
void write_manifest(const std::filesystem::path& dir, const SweepManifest& m);

/// `c` as a child's flags, appended to `args`: --preset, --config, --env-config, one --set each.
void append_config_flags(const ConfigFlags& c, std::vector<std::string>& args);
/// The policy a sweep evaluates beside its runs: its env's first prior (flocking: apf), in the
/// directory of its name.
std::string reference_policy(const SweepManifest& m);
/// The columns of the sweep's tables: its env's metrics.
std::vector<std::string> sweep_metric_names(const SweepManifest& m);

/// Whether RUN/results.json says the training completed (absent or half-written: not).
bool training_completed(const std::filesystem::path& run);
/// The evaluation in `eval_dir` if it exists and covers `episodes` episodes.
std::optional<EvalMetrics> read_evaluation(const std::filesystem::path& eval_dir, int episodes);

/// One child process of a local sweep: `spa-cli <args>`, its output appended to `log`.
struct SweepTask {
  enum Kind { kTrain, kResume, kEvaluate, kReference } kind;
  std::vector<int> members;  ///< indices into the members: a pack's (train), one (evaluate), none (reference)
  std::string label;
  std::vector<std::string> args;
  std::filesystem::path log;
};
/// "train", "resume" or "evaluate", for the sweep's log.
const char* kind_name(SweepTask::Kind k);

/// The final evaluation of members[i]'s run (into RUN/eval), logged to DIR/logs/<name>.log.
SweepTask evaluation_task(const SweepManifest& m, const std::filesystem::path& dir,
                          const std::vector<SweepMember>& members, int i, int threads);

/// What a local sweep, or one pack of it (--member), has to do; decided before anything starts.
struct SweepPlan {
  std::vector<SweepMember> members;  ///< all of the sweep's (sweep_members)
  std::vector<bool> selected;        ///< the members this call handles: all, or the pack's
  std::vector<std::string> notes;    ///< per selected member: why it is skipped, resumed or (re)trained
  std::vector<SweepTask> tasks;      ///< what starts first, in order: trainings and evaluations
  std::optional<SweepTask> reference;  ///< the reference policy's evaluation, when the whole sweep still lacks it
  bool whole = true;                 ///< the whole sweep, not one pack
  int done = 0;                      ///< trainings and evaluations found finished
  int total = 0;                     ///< two per selected run, and the reference evaluation
};

/// Skip what is finished, resume what is checkpointed, (re)train the rest: reads the run
/// directories, writes nothing. Throws std::invalid_argument for an --member that is not one of
/// the sweep's packs, and (unless opt.force) for a run trained with another configuration.
SweepPlan plan_sweep(const SweepManifest& m, const std::filesystem::path& dir, const LocalSweepOptions& opt);

}  // namespace spa::cli
