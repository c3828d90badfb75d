#pragma once
// Training: the run the algorithm registry names for learner.algo (the DDPG family's RL loop of
// Algorithm 1, rl_loop.cpp; the BC pipeline, bc_pipeline.cpp; the PPO family's rollouts,
// ppo_run.cpp; or an outside family's), with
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

#include "spa/core/evaluator.hpp"
#include "spa/core/multi_agent_env.hpp"
#include "spa/core/policy.hpp"
#include "spa/learn/learn_config.hpp"
#include "spa/learn/ppo_config.hpp"
#include "spa/learn/trained_policy.hpp"
#include "spa/learn/trainer_state.hpp"
#include "spa/learn/training_types.hpp"

namespace spdlog {
class logger;
}  // namespace spdlog

namespace spa {

/// run_dir / "checkpoints" / "latest.ckpt".
std::filesystem::path latest_checkpoint(const std::filesystem::path& run_dir);

/// The networks of `checkpoint` loaded into a model of inputs' algorithm built in memory, so that
/// --init-from is refused before any file is written: std::invalid_argument saying why (bc, a
/// policy snapshot, another family's checkpoint, a tensor of another shape).
void check_init_from(const TrainingInputs& inputs, const std::filesystem::path& checkpoint);

class Trainer {
 public:
  /// Validates the configs (std::invalid_argument) and checks that run_dir exists. Copies of
  /// the env prototype and mu are taken; mu is any Policy (the APF controller in the paper). The
  /// networks are sized from the env's specs. learner.algo picks the algorithm from the registry
  /// (algorithm_registry.hpp); ppo is the PPO family's section (read by mappo and ippo only).
  Trainer(const LearnerConfig& learner, const TrainConfig& train, const MultiAgentEnv& env,
          const Policy& mu, std::filesystem::path run_dir, const PpoConfig& ppo = PpoConfig{});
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
  /// Starts the networks and target networks from another run's (its latest.ckpt, or a
  /// checkpoint file) instead of fresh weights; the optimisers, the buffer and the counters
  /// start afresh. Call before run(). std::invalid_argument naming a tensor whose shape differs
  /// (nothing is changed then), or for behaviour cloning.
  void init_from(const std::filesystem::path& checkpoint_or_run_dir);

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
