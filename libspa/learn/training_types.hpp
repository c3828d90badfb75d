#pragma once
// What a training run reports (progress, status, result) and the training episodes' seeds:
// the types Trainer (trainer.hpp) and the runs it drives (training_run.hpp) share, in a header
// of their own so that neither includes the other's. No torch.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "spa/core/evaluator.hpp"
#include "spa/learn/trainer_state.hpp"

namespace spa {

/// Seed of training episode `episode` of run `run_seed`: 2^62 | run_seed << 32 | episode.
/// Bit 62 keeps it out of every evaluation range (evaluation seeds are < 2^62).
std::uint64_t training_episode_seed(std::uint64_t run_seed, std::int64_t episode);


/// What the progress callback receives, after every episode (and every 1000 BC iterations).
struct TrainProgress {
  TrainPhase phase = TrainPhase::kTrain;  ///< kTrain (RL), kCollect or kFit (BC)
  std::int64_t episode = 0;           ///< episodes completed
  std::int64_t episodes_total = 0;    ///< train.episodes (BC: train.bc_episodes)
  std::int64_t iteration = 0;         ///< BC fit iterations done
  std::int64_t iterations_total = 0;  ///< train.bc_iterations (0 for RL)
  std::int64_t env_steps = 0;         ///< env steps taken in training episodes
  std::int64_t env_steps_total = 0;   ///< train.env_steps (0: no budget in env steps)
  std::int64_t updates = 0;           ///< updates of every agent (RL)
  double episodes_per_s = 0.0;        ///< since this run() started, wall clock
  double iterations_per_s = 0.0;      ///< BC fit, since this run() started
  double recent_success_rate = 0.0;   ///< over the last train.progress_window episodes
  double recent_mean_reward = 0.0;    ///< over those episodes, of the mean-over-agents return
  double critic_loss = 0.0;           ///< mean over the last episode's updates (NaN if none); ppo: the value loss
  double actor_loss = 0.0;            ///< same; BC fit: the regression loss; ppo: the surrogate's loss
  double alpha = 0.0;                 ///< same, mean alpha_i
  double clone_fraction = 0.0;        ///< same, fraction of samples under the DAC mask
  double noise_sigma = 0.0;           ///< exploration sigma of the last episode (ppo: exp of the mean log-std)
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

}  // namespace spa
