#pragma once
// What the RL loop (rl_loop.cpp) and the BC pipeline (bc_pipeline.cpp) share: the run's configs,
// env and mu, its state, replay buffer and files, playing an episode, periodic evaluations,
// checkpoints (write and resume) and results.json. A subclass is one algorithm's unit of work,
// advance(); Trainer (trainer.cpp) drives it alone or in a pack. Internal to spa::learn.
//
// Determinism: every random number comes from three spa::Rng streams derived from train.seed
// (network initialisation, exploration noise, mini-batch sampling) and every episode from its
// seed, so a run is a function of its configs. A checkpoint holds everything that evolves: the
// networks, target networks and Adam moments (the subclass's), the replay buffer and the
// TrainerState (both Rng states, counters, the recent-episode window, the metrics files'
// lengths, and inside an episode that episode's actions, which resuming replays).

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/run_dir.hpp"
#include "learn/checkpoint_file.hpp"
#include "learn/replay_buffer.hpp"
#include "learn/learn_config.hpp"
#include "learn/trained_policy.hpp"
#include "learn/trainer_state.hpp"
#include "learn/training_types.hpp"
#include "nn/network.hpp"

namespace spdlog {
class logger;
}  // namespace spdlog

namespace spa {

class TrainingRun {
 public:
  /// The configs are valid and the shapes checked (Trainer's constructor does both).
  TrainingRun(const LearnerConfig& learner, const TrainConfig& train, const MultiAgentEnv& env,
              const Policy& mu, std::filesystem::path run_dir);
  virtual ~TrainingRun();
  TrainingRun(const TrainingRun&) = delete;
  TrainingRun& operator=(const TrainingRun&) = delete;

  /// Opens the metrics files (fresh, or cut back to the checkpoint's lengths) and the clock.
  void start();
  /// One unit of work (an env step, a BC fit iteration) with what ends an episode or an
  /// iteration; false once the budget is spent, then without doing anything.
  virtual bool advance(const ProgressCallback& report) = 0;
  /// Completed: checkpoint, then a final evaluation unless the last one saw these parameters;
  /// interrupted: checkpoint. Then results.json.
  TrainResult finish(TrainStatus status);
  /// Trainer::resume, from a checkpoint file (Trainer resolves a run directory to its
  /// latest.ckpt).
  void resume(const std::filesystem::path& checkpoint);
  /// Trainer::init_from, from a checkpoint file: the networks of another run, before training.
  void init_from(const std::filesystem::path& checkpoint);
  std::unique_ptr<ActorPolicy> policy() const;
  void set_logger(std::shared_ptr<spdlog::logger> logger) { log_ = std::move(logger); }

 protected:
  // --- the algorithm's part ---
  virtual nn::Network& actor() const = 0;
  /// Every network whose parameters must stay finite.
  virtual std::vector<nn::Network*> networks() const = 0;
  virtual void save_model(CheckpointWriter& out) const = 0;
  virtual void load_model(const CheckpointReader& in) = 0;
  /// The networks (not the optimisers) of another run's checkpoint; std::invalid_argument where
  /// the algorithm cannot start from one.
  virtual void load_weights(const CheckpointReader& in) = 0;
  /// Whether train.csv's q_mu column holds a value.
  virtual bool logs_q_mu() const = 0;
  /// The phase a (re)started run is in, from the phase it was left in.
  virtual TrainPhase starting_phase(TrainPhase left_in) const = 0;
  /// TrainProgress's totals.
  virtual std::int64_t episodes_total() const = 0;
  virtual std::int64_t iterations_total() const { return 0; }
  /// Where periodic evaluations are counted (episodes or iterations), and whether there are any.
  virtual std::int64_t eval_position() const { return state_.episode; }
  virtual bool evaluates() const { return tc_.eval_every > 0; }

  // --- playing episodes ---
  /// o = reset(the episode's seed), mu(o); the tally, the action record and N start afresh.
  void begin_episode();
  /// Adds the deterministic actions' thrust |u0| to the tally.
  void tally_thrust(const AgentArray& deterministic);
  /// o' = env(a); stores (o, a, r, o', mu(o), mu(o')); then o = o'. The result is the env's,
  /// valid until its next step.
  const StepResult& step(const AgentArray& action);
  /// train.csv's row of the episode that ended with r; the episode counter moves on.
  void end_episode(const StepResult& r);

  // --- outputs ---
  void periodic_eval(std::int64_t at);
  /// checkpoints/<kind>_<at>.ckpt (a policy snapshot), then latest.ckpt.
  void save_snapshot(const char* kind, std::int64_t at);
  TrainProgress progress() const;
  /// Logs the fault with where it happened, marks results.json and throws NumericalFault. No
  /// checkpoint is written after it, so checkpoints/latest.ckpt stays the last good state.
  [[noreturn]] void numerical_fault(const std::string& what);

  std::shared_ptr<spdlog::logger> log_;
  LearnerConfig lc_;
  TrainConfig tc_;
  std::unique_ptr<MultiAgentEnv> env_;
  std::unique_ptr<Policy> mu_;
  RunDir dir_;
  int n_ = 0, obs_dim_ = 0, act_dim_ = 0;
  std::unique_ptr<ReplayBuffer> buffer_;
  std::vector<int> ids_, next_ids_;  // neighbour ids of obs_ and of the next observation (set critic)
  TrainerState state_;
  double sigma_ = 0.0;  ///< the exploration sigma of the episode in progress
  AgentArray obs_, mu_obs_, mu_next_;  ///< o, mu(o), and mu(o') while a step is stored

 private:
  Json fingerprint() const;
  void check_parameters();
  std::filesystem::path save_checkpoint(const std::string& file, bool resumable);
  void save_latest() { last_checkpoint_ = save_checkpoint("latest.ckpt", true); }
  /// "completed", "interrupted" or "numerical_fault" (then with the error).
  void write_results(const std::string& status, const std::string& error = "");
  ActorWeights actor_weights() const;

  std::unique_ptr<CsvAppender> train_csv_, eval_csv_;
  std::filesystem::path last_checkpoint_;
  std::chrono::steady_clock::time_point started_;
  std::int64_t episodes_at_start_ = 0, iterations_at_start_ = 0;
};

/// The two algorithms' runs (rl_loop.cpp, bc_pipeline.cpp).
std::unique_ptr<TrainingRun> make_rl_loop(const LearnerConfig& learner, const TrainConfig& train,
                                          const MultiAgentEnv& env, const Policy& mu,
                                          std::filesystem::path run_dir);
std::unique_ptr<TrainingRun> make_bc_pipeline(const LearnerConfig& learner,
                                              const TrainConfig& train, const MultiAgentEnv& env,
                                              const Policy& mu, std::filesystem::path run_dir);

}  // namespace spa
