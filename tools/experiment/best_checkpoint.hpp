#pragma once
// `--checkpoint best` (spa-cli evaluate, render, export; Python's load_policy): which of a run's
// checkpoints scored highest on its periodic evaluation.

#include <filesystem>
#include <string>

namespace spa {

struct BestCheckpoint {
  std::filesystem::path file;  ///< RUN/checkpoints/episode_N.ckpt (BC: iteration_N.ckpt) or latest.ckpt
  std::string success_metric, return_metric;  ///< the env's (success_metric_name, return_metric_name)
  double success = 0, ret = 0;  ///< its periodic evaluation's means
  int compared = 0;             ///< checkpoints that held an evaluated policy
};

/// Of the run's periodic snapshots (episode_N.ckpt, BC's iteration_N.ckpt) and, for a completed
/// run, its final checkpoint, the one whose periodic evaluation (eval.csv's row at its episode or
/// iteration: train.eval_episodes on the periodic seeds, disjoint from the final evaluation's)
/// has the highest success metric, the higher return breaking a tie, the later row a full tie. A
/// selection on the periodic seeds, so that an evaluation of it on the final seeds stays
/// unbiased. std::invalid_argument ("invalid --checkpoint = best: ...") when the run has no
/// periodic evaluation or no checkpoint holds an evaluated policy.
BestCheckpoint best_checkpoint(const std::filesystem::path& run);

}  // namespace spa
