#pragma once
// The learner of SPEC section 7: MADDPG, with SPA-MARL's two changes (the critic target and the
// dynamic action cloning actor loss) behind the flags of LearnerConfig; or MATD3 (learner.base)
// under the same two changes. Internal to spa::learn (it includes torch); the trainer is the
// public face.
//
// This is the fast version of reference_update.cpp, which states the same update plainly (per
// agent its own torch::nn modules and Adam, autograd, a loop over the agents) and is the file to
// read against the paper. What this one does differently, for speed alone: each network group
// of all agents is one BatchedMlp (one flat buffer, one small_gemm per agent and layer on raw
// floats, no torch operator in an update); the backward passes are written out by hand; all
// critics step before all actors (the same computation: learner.cpp says why); the SPA target's
// two candidates and DAC's Q_pi and Q_mu are each one critic pass over 2 B rows; Adam, the soft
// update and the clipping run over flat arrays (FlatAdam); the mini-batch is copied into tensors
// allocated once. tests/learner_test.cpp checks that the two give the same gradients and weights
// over four updates of every preset.

#include <cstdint>
#include <memory>
#include <vector>

#include "learn/batched_mlp.hpp"
#include "learn/checkpoint_file.hpp"
#include "learn/flat_adam.hpp"
#include "learn/learn_config.hpp"
#include "learn/replay_buffer.hpp"

namespace spa {

/// Means over agents of one update's losses and diagnostics.
struct UpdateStats {
  double critic_loss = 0.0;     ///< mean (Q - y)^2 (matd3: over both critics)
  /// matd3 delays the actor: on an update without an actor step the actor-side fields below
  /// repeat those of the last actor step (so train.csv's means stay means over actor steps)
  bool actor_updated = true;
  double actor_loss = 0.0;      ///< the full actor loss, including the cloning and penalty terms
  double alpha = 0.0;           ///< alpha_i = mean |Q_pi| (0 for the maddpg actor loss)
  double clone_fraction = 0.0;  ///< fraction of samples cloned (DAC mask; 1 for naive, 0 for maddpg)
  double q_mean = 0.0;          ///< mean Q_pi
  double q_mu_mean = 0.0;       ///< mean Q_mu (dac, or learner.log_q_mu); NaN when not evaluated
  double actor_grad_norm = 0.0; ///< mean over agents of the actor's gradient norm (before clipping)
};

/// Per-sample values of the last update, agent-major ([n * batch], agent i's sample b at
/// i * batch + b), kept for tests and diagnostics.
struct UpdateTrace {
  std::vector<float> target;  ///< y
  /// matd3: the clipped smoothing noise added to pi'_j(o'_j), [n_j, n_i * batch, act_dim] (the
  /// layout of the target actor's output: agent j's action on agent i's sample b at row i B + b)
  std::vector<float> target_noise;
  std::vector<float> q;       ///< Q_i(o, a) before the critic step
  std::vector<float> q_pi;    ///< Q_i(o, .. pi_i(o_i) ..) after the critic step
  std::vector<float> q_mu;    ///< Q_mu (dac, or learner.log_q_mu; empty otherwise)
  std::vector<float> mask;    ///< 1{Q_mu > Q_pi} (dac), 1 (naive), 0 (maddpg)
  std::vector<double> alpha;  ///< [n]
};

class Learner {
 public:
  /// Networks sized from the env's spaces; initial weights drawn from init_rng. The config
  /// must be valid (validate() is called).
  Learner(const LearnerConfig& cfg, int num_agents, int obs_dim, int act_dim, Rng& init_rng);

  /// One update of every agent, each from its own mini-batch drawn with sample_rng (matd3: then
  /// the target-smoothing noise, from the same generator).
  UpdateStats update(const ReplayBuffer& buffer, Rng& sample_rng);
  /// The same from given indices [n * batch] (agent i's sample b at i * batch + b); matd3 with
  /// target smoothing draws its noise from noise_rng (std::invalid_argument when null).
  UpdateStats update(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
                     Rng* noise_rng = nullptr);

  /// Deterministic actions: observations [n, obs_dim] -> actions [n, act_dim] in [-1, 1].
  void act(const AgentArray& observations, AgentArray& actions);

  BatchedMlp& actor() { return actor_; }
  BatchedMlp& critic() { return critic_; }
  BatchedMlp& target_actor() { return target_actor_; }
  BatchedMlp& target_critic() { return target_critic_; }
  /// matd3's second critic and its target (empty holders under maddpg).
  BatchedMlp& critic2() { return critic2_; }
  BatchedMlp& target_critic2() { return target_critic2_; }
  bool twin_critics() const { return cfg_.base == BaseLearner::kMatd3; }
  FlatAdam& actor_adam() { return actor_adam_; }
  FlatAdam& critic_adam() { return critic_adam_; }
  const UpdateTrace& trace() const { return trace_; }
  const LearnerConfig& config() const { return cfg_; }
  /// Whether an update evaluates Q_mu (UpdateStats::q_mu_mean, UpdateTrace::q_mu): the dac
  /// actor loss needs it, learner.log_q_mu asks for it.
  bool evaluates_q_mu() const { return cfg_.actor_loss == ActorLoss::kDac || cfg_.log_q_mu; }

  /// Networks, target networks and optimiser states under the "learner." records.
  void save(CheckpointWriter& out) const;
  /// Restores what save() wrote; std::invalid_argument when shapes differ.
  void load(const CheckpointReader& in);

 private:
  void gather_batch(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices);
  void update_critics(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
                      Rng* noise_rng, UpdateStats& stats);
  void smooth_target_actions(const torch::Tensor& next_actions, Rng& rng);
  void update_actors(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
                     UpdateStats& stats);

  LearnerConfig cfg_;
  std::int64_t n_, obs_dim_, act_dim_, batch_;
  BatchedMlp actor_, critic_, target_actor_, target_critic_;
  BatchedMlp critic2_, target_critic2_;  // matd3
  FlatAdam actor_adam_, critic_adam_;
  std::unique_ptr<FlatAdam> critic2_adam_;  // matd3
  std::int64_t updates_ = 0;                // matd3: updates so far (the actor steps on every d-th)
  UpdateStats last_actor_stats_;            // matd3: what an update without an actor step repeats

  // mini-batch tensors, filled through raw pointers (shapes in gather_batch)
  torch::Tensor critic_in_, actor_in_, target_actor_in_, next_critic_in_, actor_q_in_;
  torch::Tensor grad_q_, grad_q_pi_, grad_actor_pre_, act_in_;
  std::vector<float> reward_, not_terminated_, mu_own_, next_actions_;
  std::vector<std::int64_t> indices_;
  MlpTape target_actor_tape_, target_critic_tape_, critic_tape_, actor_tape_, critic_actor_tape_,
      act_tape_, target_critic2_tape_, critic2_tape_;
  UpdateTrace trace_;
};

}  // namespace spa
