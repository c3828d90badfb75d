#pragma once
// Training: the RL loop of Algorithm 1 (rl_loop.cpp) or the BC pipeline (bc_pipeline.cpp), with
// the run-directory outputs of core/run_dir.hpp (metrics/train.csv, metrics/eval.csv,
// checkpoints/, results.json). No torch in this header: the CLI includes it.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/evaluator.hpp"
#include "core/multi_agent_env.hpp"
#include "core/policy.hpp"
#include "learn/learn_config.hpp"
#include "learn/trained_policy.hpp"
#include "learn/trainer_state.hpp"

namespace spdlog {
class logger;
}

namespace spa {

/// Seed of training episode `episode` of run `run_seed`: 2^62 | run_seed << 32 | episode.
/// Bit 62 keeps it out of every evaluation range (evaluation seeds are < 2^62).
std::uint64_t training_episode_seed(std::uint64_t run_seed, std::int64_t episode);

/// run_dir / "checkpoints" / "latest.ckpt".
std::filesystem::path latest_checkpoint(const std::filesystem::path& run_dir);

/// What the progress callback receives, after every episode (and every 1000 BC iterations).
struct TrainProgress {
  TrainPhase phase = TrainPhase::kTrain;  ///< kTrain (RL), kCollect or kFit (BC)
  std::int64_t episode = 0;           ///< episodes completed
  std::int64_t episodes_total = 0;    ///< train.episodes (BC: train.bc_episodes)
  std::int64_t iteration = 0;         ///< BC fit iterations done
  std::int64_t iterations_total = 0;  ///< train.bc_iterations (0 for RL)
  std::int64_t env_steps = 0;         ///< env steps taken in training episodes
  std::int64_t updates = 0;           ///< updates of every agent (RL)
  double episodes_per_s = 0.0;        ///< since this run() started, wall clock
  double iterations_per_s = 0.0;      ///< BC fit, since this run() started
  double recent_success_rate = 0.0;   ///< over the last train.progress_window episodes
  double recent_mean_reward = 0.0;    ///< over those episodes, of the mean-over-agents return
  double critic_loss = 0.0;           ///< mean over the last episode's updates (NaN if none)
  double actor_loss = 0.0;            ///< same; BC fit: the regression loss
  double alpha = 0.0;                 ///< same, mean alpha_i
  double clone_fraction = 0.0;        ///< same, fraction of samples under the DAC mask
  double noise_sigma = 0.0;           ///< exploration sigma of the last episode
  bool has_eval = false;              ///< whether last_eval holds an evaluation
  EvalMetrics last_eval;              ///< the latest periodic evaluation
};

using ProgressCallback = std::function<void(const TrainProgress&)>;

enum class TrainStatus {
  kCompleted,
  kInterrupted,
  kNumericalFault,  ///< only from run_pack (a single run() throws NumericalFault instead)
};

/// A non-finite loss or parameter: the run stopped (results.json says "numerical_fault") and its
/// checkpoints/latest.ckpt is the last good state, never one written after the fault.
class NumericalFault : public std::runtime_error {
 public:
  explicit NumericalFault(const std::string& what) : std::runtime_error(what) {}
};

struct TrainResult {
  TrainStatus status = TrainStatus::kCompleted;
  std::int64_t episodes = 0;
  std::int64_t env_steps = 0;
  std::int64_t updates = 0;
  std::int64_t iterations = 0;        ///< BC fit iterations
  std::filesystem::path checkpoint;   ///< the checkpoint written last
  bool has_eval = false;
  EvalMetrics last_eval;
  double wall_s = 0.0;
  std::string error;                  ///< kNumericalFault: what happened
};

/// Progress of the run at `index` of a pack (Trainer::run_pack).
using PackProgressCallback = std::function<void(std::size_t index, const TrainProgress&)>;

class Trainer {
 public:
  /// Validates both configs (std::invalid_argument) and checks that run_dir exists. Copies of
  /// the env prototype and mu are taken; mu is any Policy (the APF controller in the paper). The
  /// networks are sized from the env's specs.
  Trainer(const LearnerConfig& learner, const TrainConfig& train, const MultiAgentEnv& env,
          const Policy& mu, std::filesystem::path run_dir);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  /// Restores the complete state of a checkpoint (a file, or a run dir's latest.ckpt), so that
  /// run() continues bit-identically to an uninterrupted run; the metrics files are cut back to
  /// what they held at the checkpoint. The configs may differ from the checkpoint's only in
  /// budget and bookkeeping fields (train.episodes, bc_iterations, threads, save intervals,
  /// progress_window); anything else, other shapes, or a truncated or corrupted file throws
  /// std::invalid_argument.
  void resume(const std::filesystem::path& checkpoint_or_run_dir);

  /// Trains until the budget is spent or *stop becomes true (checked after every env step and
  /// every BC iteration; the step is finished, a checkpoint written, kInterrupted returned).
  /// Logs through spdlog; never prints otherwise.
  TrainResult run(const ProgressCallback& progress = {}, const std::atomic<bool>* stop = nullptr);

  /// Several runs trained in lock-step in this thread (a pack of seeds): one env step (or BC
  /// iteration) of each in turn until each has spent its budget. The runs share nothing, so
  /// each one's outputs are exactly those of its own run(): the pack only saves processes and
  /// memory (one LibTorch). The stop flag is checked after every round; then every unfinished
  /// run writes its checkpoint and returns kInterrupted. A numerical fault ends only its run
  /// (kNumericalFault, its results.json says so); other exceptions propagate.
  static std::vector<TrainResult> run_pack(const std::vector<Trainer*>& runs,
                                           const PackProgressCallback& progress = {},
                                           const std::atomic<bool>* stop = nullptr);

  /// The current actors as a deterministic policy.
  std::unique_ptr<ActorPolicy> policy() const;

  /// Where this run logs (default: spdlog's default logger); a pack gives each run its own.
  void set_logger(std::shared_ptr<spdlog::logger> logger);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spa
