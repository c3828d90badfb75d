#pragma once
// A training run, whatever trains it: the run's configs, env and mu, its state and files,
// periodic evaluations, checkpoints (write and resume) and results.json. A subclass is one kind
// of run's unit of work, advance(), and owns what its algorithm holds (networks, a replay buffer
// or rollouts); Trainer (trainer.cpp) drives it alone or in a pack, and the algorithm registry
// (algorithm_registry.hpp) says which subclass trains which name (make_training_run):
//   OffPolicyRun (off_policy_run.hpp): one env, episodes one at a time, a replay buffer; the RL
//     loop of the DDPG family (rl_loop.cpp) and the BC pipeline (bc_pipeline.cpp) on it;
//   the PPO family's on-policy run (ppo_run.cpp): rollouts of T steps from B envs of VecEnv.
//
// Determinism: every random number comes from spa::Rng streams derived from train.seed
// (network initialisation, exploration, sampling) and every episode from its seed, so a run is a
// function of its configs. A checkpoint holds everything that evolves: what the subclass writes
// (networks, optimiser states, its buffer) and the TrainerState (the Rng states, counters, the
// recent-episode window, the metrics files' lengths, the episodes in progress).

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "spa/core/event_file.hpp"
#include "spa/core/run_dir.hpp"
#include "spa/learn/algorithm_registry.hpp"
#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/learn_config.hpp"
#include "spa/learn/ppo_config.hpp"
#include "spa/learn/trained_policy.hpp"
#include "spa/learn/trainer_state.hpp"
#include "spa/learn/training_types.hpp"
#include "spa/nn/network.hpp"

namespace spdlog {
class logger;
}  // namespace spdlog

namespace spa {

class TrainingRun {
 public:
  /// The configs are valid and the shapes checked (Trainer's constructor does both).
  TrainingRun(const TrainingInputs& in, std::filesystem::path run_dir);
  virtual ~TrainingRun();
  TrainingRun(const TrainingRun&) = delete;
  TrainingRun& operator=(const TrainingRun&) = delete;

  /// Opens the metrics files (fresh, or cut back to the checkpoint's lengths) and the clock.
  void start();
  /// One unit of work (an env step, a rollout and its update, a BC fit iteration) with what ends
  /// an episode or an iteration; false once the budget is spent, then without doing anything.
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
  /// The deterministic actors as plain weights (evaluations, policy snapshots, the exports).
  /// Default: the tanh MLP actor() with learner.actor_hidden, one group when shared.
  virtual ActorWeights actor_weights() const;
  virtual nn::Network& actor() const = 0;
  /// Every network whose parameters must stay finite.
  virtual std::vector<nn::Network*> networks() const = 0;
  /// What a checkpoint holds besides the trainer's state and the policy records; save_model
  /// writes it after them (resumable checkpoints only), load_model reads it back with the
  /// checkpoint's state (not yet this run's).
  virtual void save_model(CheckpointWriter& out) const = 0;
  virtual void load_model(const CheckpointReader& in, const TrainerState& state) = 0;
  /// After resume() has restored the state: put the env(s) back where the checkpoint left them
  /// (`where` prefixes a message that refuses it).
  virtual void restore_episodes(const std::string& /*where*/) {}
  /// Before a checkpoint's state.json is written: the state fields only the subclass knows.
  virtual void prepare_state() {}
  /// The networks (not the optimisers) of another run's checkpoint; std::invalid_argument where
  /// the algorithm cannot start from one.
  virtual void load_weights(const CheckpointReader& in) = 0;
  /// The phase a (re)started run is in, from the phase it was left in.
  virtual TrainPhase starting_phase(TrainPhase left_in) const = 0;
  /// TrainProgress's totals.
  virtual std::int64_t episodes_total() const = 0;
  virtual std::int64_t iterations_total() const { return 0; }
  /// Where periodic evaluations are counted (episodes or iterations), and whether there are any.
  virtual std::int64_t eval_position() const { return state_.episode; }
  virtual bool evaluates() const { return tc_.eval_every > 0; }
  /// train.csv's columns after the returns ("updates,critic_loss,..."), without a leading comma.
  virtual std::string train_columns() const = 0;
  /// The fingerprint's "learner" object (and any other object the algorithm adds to fp):
  /// everything a resumed run must share with the run it continues.
  virtual void fingerprint_algorithm(Json& fp) const;
  /// The algorithm's fields of the progress callback (losses, ...).
  virtual void fill_progress(TrainProgress& /*p*/) const {}

  // --- for the subclasses ---
  /// train.csv's row of an episode that ended (seed, outcome code, length, per-agent returns,
  /// then `values`: the algorithm's columns, each with its leading comma, and the line's end);
  /// the episode counter and the recent-episode window move on.
  void append_train_row(std::uint64_t seed, int outcome, int length, const std::vector<double>& returns,
                        const std::string& values);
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
  PpoConfig pc_;
  std::unique_ptr<MultiAgentEnv> env_;
  std::unique_ptr<Policy> mu_;
  RunDir dir_;
  int n_ = 0, obs_dim_ = 0, act_dim_ = 0;
  TrainerState state_;

 private:
  Json fingerprint() const;
  void check_parameters();
  std::filesystem::path save_checkpoint(const std::string& file, bool resumable);
  void save_latest() { last_checkpoint_ = save_checkpoint("latest.ckpt", true); }
  /// "completed", "interrupted" or "numerical_fault" (then with the error).
  void write_results(const std::string& status, const std::string& error = "");

  // TensorBoard (RUN/tb): the writer, and the training window's sums of every train.csv column
  // since the last multiple of train.progress_window (a resume rebuilds them from train.csv)
  struct TbWindow {
    std::vector<std::string> names;  // "return", "success", then the algorithm's columns
    std::vector<double> sums;
    std::vector<std::int64_t> counts;  // finite values only
    std::chrono::steady_clock::time_point since;
    std::int64_t updates_at_start = 0;
  };
  void open_tensorboard(bool resumed);
  void add_to_window(const std::vector<double>& values);
  void write_window();
  /// Runs f on the writer; a failure is one warning and the end of the event files (training
  /// goes on: the CSVs and checkpoints are what the run is).
  template <class F>
  void tb(F&& f);
  std::unique_ptr<EventFileWriter> tb_;
  TbWindow window_;

  std::unique_ptr<CsvAppender> train_csv_, eval_csv_;
  std::filesystem::path last_checkpoint_;
  std::chrono::steady_clock::time_point started_;
  std::int64_t episodes_at_start_ = 0, iterations_at_start_ = 0;
};

/// The run that trains inputs.learner.algo: the registry's kind of run for a built-in family
/// (off-policy: the RL loop; behaviour cloning: the BC pipeline; on-policy: the PPO run), an
/// outside family's own make_run otherwise.
std::unique_ptr<TrainingRun> make_training_run(const TrainingInputs& inputs, std::filesystem::path run_dir);

/// The built-in kinds' runs (rl_loop.cpp, bc_pipeline.cpp, ppo_run.cpp).
std::unique_ptr<TrainingRun> make_rl_loop(const TrainingInputs& inputs, std::filesystem::path run_dir);
std::unique_ptr<TrainingRun> make_bc_pipeline(const TrainingInputs& inputs, std::filesystem::path run_dir);
std::unique_ptr<TrainingRun> make_ppo_run(const TrainingInputs& inputs, std::filesystem::path run_dir);


}  // namespace spa
