#pragma once
// What the off-policy kinds of run share (the DDPG family's RL loop, rl_loop.cpp, and the BC
// pipeline, bc_pipeline.cpp): one env playing one episode at a time, every transition stored in
// a replay buffer with mu's actions, and train.csv's columns of the DDPG family's updates.
// Resuming replays the episode in progress from its seed and its actions so far (no env-specific
// snapshot). Internal to spa::learn.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "spa/learn/replay_buffer.hpp"
#include "spa/learn/training_run.hpp"

namespace spa {

class OffPolicyRun : public TrainingRun {
 public:
  OffPolicyRun(const TrainingInputs& in, std::filesystem::path run_dir);
  ~OffPolicyRun() override;

 protected:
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

  /// Whether train.csv's q_mu column holds a value.
  virtual bool logs_q_mu() const = 0;

  // TrainingRun's: the buffer is part of the model, the episode in progress of the state
  void load_model(const CheckpointReader& in, const TrainerState& state) override;
  void restore_episodes(const std::string& where) override;
  void prepare_state() override;
  std::string train_columns() const override;
  void fill_progress(TrainProgress& p) const override;
  /// The algorithm's networks and optimisers (save_model writes them, then the buffer).
  virtual void save_networks(CheckpointWriter& out) const = 0;
  virtual void load_networks(const CheckpointReader& in) = 0;
  void save_model(CheckpointWriter& out) const final;

  std::unique_ptr<ReplayBuffer> buffer_;
  std::vector<int> ids_, next_ids_;  // neighbour ids of obs_ and of the next observation (set critic)
  double sigma_ = 0.0;  ///< the exploration sigma of the episode in progress
  AgentArray obs_, mu_obs_, mu_next_;  ///< o, mu(o), and mu(o') while a step is stored
};

}  // namespace spa
