// A sweep as Slurm batch scripts: runs.txt (a line per pack), sweep.sbatch (a job array, a pack
// per task, each task `spa-cli sweep --member LABEL`), aggregate.sbatch (the APF evaluation, then
// `spa-cli sweep --aggregate-only`) and submit.sh, which submits the two.

#include <stdexcept>

#include "sweep_plan.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

namespace {

void write_script(const fs::path& path, const std::string& text) {
  write_file_atomic(path, text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
}

/// What the scripts share: where things are, quoted for the shell, and the sizes.
struct SlurmSweep {
  const SweepManifest& m;
  fs::path dir;                     ///< absolute
  std::string cli, sweep, threads;  ///< the binary and DIR shell-quoted; --threads-per-run
  std::vector<SweepMember> members;
  std::vector<SweepPack> packs;
};

/// runs.txt: "label algo seed,seed,..." per pack, the array task's index its line's.
std::string runs_list(const SlurmSweep& s) {
  std::string list;
  for (const auto& pk : s.packs) {
    std::string seeds;
    for (int i : pk.members) seeds += (seeds.empty() ? "" : ",") + std::to_string(s.members[i].seed);
    list += pk.label + " " + pk.algo + " " + seeds + "\n";
  }
  return list;
}

/// The end of both scripts' headers: one task of --threads-per-run CPUs, its output file under
/// DIR/logs, strict bash, and where the binary and the sweep are.
std::string task_preamble(const SlurmSweep& sw, const std::string& output) {
  std::string s;
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=" + sw.threads + "\n";
  s += "#SBATCH --output=" + (sw.dir / "logs" / output).string() + "\n";
  s += "set -euo pipefail\n";
  s += "spa_cli=" + sw.cli + "\n";
  s += "sweep=" + sw.sweep + "\n";
  return s;
}

/// sweep.sbatch: an array task per pack (at most `max_parallel` at a time when > 0), requeueable.
std::string array_script(const SlurmSweep& sw, int max_parallel, bool force) {
  std::string array = "0-" + std::to_string(sw.packs.size() - 1);
  if (max_parallel > 0) array += "%" + std::to_string(max_parallel);
  std::string s;
  s += "#!/bin/bash\n";
  s += "# Written by `" + program_name() + " sweep --emit slurm`. One array task per line of runs.txt (label algo seeds): it\n";
  s += "# trains that pack of seeds in one process (resumes it, or skips the runs already finished) and\n";
  s += "# evaluates each of its runs.\n";
  s += "#SBATCH --job-name=spa-sweep\n";
  s += "#SBATCH --requeue\n";
  s += "#SBATCH --open-mode=append\n";
  s += "#SBATCH --array=" + array + "\n";
  s += task_preamble(sw, "slurm-%A_%a.out");
  s += "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"$sweep/runs.txt\")\n";
  s += "read -r label _ <<<\"$line\" || true\n";
  s += "if [ -z \"${label:-}\" ]; then echo \"no line $SLURM_ARRAY_TASK_ID in $sweep/runs.txt\" >&2; exit 2; fi\n";
  s += "exec >>\"$sweep/logs/$label.log\" 2>&1\n";
  s += "echo \"=== $(date '+%F %T') slurm task ${SLURM_ARRAY_JOB_ID:-?}_${SLURM_ARRAY_TASK_ID} on $(hostname): $label"
       " (restart ${SLURM_RESTART_COUNT:-0})\"\n";
  s += "# skip what is finished, resume what is checkpointed, train the rest: the local sweep's rule, in\n";
  s += "# " + program_name() + ". Slurm's SIGTERM (preemption, scontrol requeue) checkpoints the training; the requeued\n";
  s += "# task resumes it.\n";
  s += "exec \"$spa_cli\" sweep --out \"$sweep\" --member \"$label\" --threads-per-run " + sw.threads +
       (force ? " --force" : "") + "\n";
  return s;
}

/// aggregate.sbatch: the APF evaluation under the runs' config flags, then --aggregate-only.
std::string aggregate_script(const SlurmSweep& sw) {
  std::vector<std::string> apf_flags;
  append_config_flags(sw.m.config, apf_flags);
  std::string a;
  a += "#!/bin/bash\n";
  a += "# Written by `" + program_name() + " sweep --emit slurm`; runs after every task of sweep.sbatch succeeded:\n";
  a += "# evaluates the APF controller once, then pools the runs' evaluations into aggregate.csv.\n";
  a += "#SBATCH --job-name=spa-sweep-aggregate\n";
  a += task_preamble(sw, "aggregate-%j.out");
  const std::string ref = reference_policy(sw.m);
  a += "if [ ! -f \"$sweep/" + ref + "/metrics.json\" ]; then\n";
  a += "  \"$spa_cli\" evaluate --policy " + ref + " --episodes " + std::to_string(sw.m.eval_episodes) + " --threads " +
       sw.threads + " --out \"$sweep/" + ref + "\" --force" + join_quoted(apf_flags) + " >>\"$sweep/logs/" + ref + ".log\" 2>&1\n";
  a += "fi\n";
  a += "\"$spa_cli\" sweep --out \"$sweep\" --aggregate-only\n";
  return a;
}

/// submit.sh: the array, then the aggregation to run once every task of it succeeded.
std::string submit_script(const SlurmSweep& sw) {
  std::string sub;
  sub += "#!/bin/bash\n";
  sub += "# Submits the sweep's job array, and the aggregation to run once all of it succeeded.\n";
  sub += "# Extra arguments go to both sbatch calls (e.g. --partition=P --time=HH:MM:SS).\n";
  sub += "set -euo pipefail\n";
  sub += "cd " + sw.sweep + "\n";
  sub += "jid=$(sbatch --parsable \"$@\" " + shell_quote((sw.dir / "sweep.sbatch").string()) + ") && \\\n";
  sub += "  ajid=$(sbatch --parsable \"$@\" --dependency=afterok:\"${jid%%;*}\" " +
         shell_quote((sw.dir / "aggregate.sbatch").string()) + ")\n";
  sub += "echo \"submitted job array ${jid%%;*} (" + std::to_string(sw.packs.size()) + " tasks, " +
         std::to_string(sw.members.size()) + " runs) and aggregation ${ajid%%;*}\"\n";
  return sub;
}

}  // namespace

std::string write_slurm_scripts(const SweepManifest& m, const fs::path& dir_in, int max_parallel,
                                int threads_per_run, bool force) {
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  SlurmSweep sw{m, dir, shell_quote(m.spa_cli), shell_quote(dir.string()), std::to_string(threads_per_run),
                sweep_members(m), {}};
  // #SBATCH lines are not shell words: a quoted path there would not survive sbatch's parsing
  if (dir.string().find_first_of(" \t\n") != std::string::npos)
    throw std::invalid_argument("--emit slurm: --out '" + dir.string() + "' contains whitespace, which #SBATCH "
                                "--output cannot hold; choose another directory");
  write_manifest(dir, m);
  sw.packs = sweep_packs(m);

  write_file_atomic(dir / "runs.txt", runs_list(sw));
  write_script(dir / "sweep.sbatch", array_script(sw, max_parallel, force));
  write_script(dir / "aggregate.sbatch", aggregate_script(sw));
  write_script(dir / "submit.sh", submit_script(sw));
  return "bash " + shell_quote((dir / "submit.sh").string());
}

}  // namespace spa::cli
