#pragma once
// The learner of SPEC section 7: MADDPG, with SPA-MARL's two changes (the critic target and the
// dynamic action cloning actor loss) behind the flags of LearnerConfig; or MATD3 (learner.base)
// under the same two changes. Torch-free; the trainer is its public face.
//
// The networks are nn::Network's, made by the backend learner.backend names (network_backend.hpp):
// each network of all agents is one network of n groups (an agent per group; learner.network =
// set or attention: one group, shared by all, the critic pooling the neighbours' records). Under
// the native backend their layers own their backward passes and no torch operator runs; under
// the torch backend they are torch::nn modules differentiated by autograd and stepped by
// torch::optim::Adam. Everything else below is the same code for both. All critics step before
// all actors (the same computation: learner.cpp says why); the SPA target's two candidates and
// DAC's Q_pi and Q_mu are each one critic pass over 2 B rows; the soft update and the clipping
// run over each network's flat parameters.
// tests/reference_update.cpp states the same update plainly (per agent its own torch::nn
// modules and Adam, autograd, a loop over the agents), and tests/learner_test.cpp checks that
// the two give the same gradients and weights over four updates of every preset.

#include <cstdint>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "spa/core/types.hpp"
#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/learn_config.hpp"
#include "spa/learn/mini_batch.hpp"
#include "spa/learn/replay_buffer.hpp"
#include "spa/learn/network_backend.hpp"
#include "spa/nn/flat_adam.hpp"
#include "spa/nn/network.hpp"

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
  /// matd3: the clipped smoothing noise added to pi'_j(o'_j), in the layout of the target
  /// actor's output (MiniBatch::target_actor_in): per-agent MLP [n_j, n_i * batch, act_dim],
  /// agent j's action on agent i's sample b at row i B + b; set network [n_i, batch (k + 1),
  /// act_dim], agent i's own next action then its k neighbours' (row b (k + 1) + e)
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
  /// must be valid (validate() is called). learner.network = set needs neighbour_set, the
  /// observation's slice of neighbour records (BoxSpec::set_slice), and a buffer keeping their
  /// ids (ReplayBuffer's neighbours = its members).
  Learner(const LearnerConfig& cfg, int num_agents, int obs_dim, int act_dim, Rng& init_rng,
          const Slice& neighbour_set = {});

  /// One update of every agent, each from its own mini-batch drawn with sample_rng (matd3: then
  /// the target-smoothing noise, from the same generator).
  UpdateStats update(const ReplayBuffer& buffer, Rng& sample_rng);
  /// The same from given indices [n * batch] (agent i's sample b at i * batch + b); matd3 with
  /// target smoothing draws its noise from noise_rng (std::invalid_argument when null).
  UpdateStats update(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
                     Rng* noise_rng = nullptr);

  /// Deterministic actions: observations [n, obs_dim] -> actions [n, act_dim] in [-1, 1].
  void act(const AgentArray& observations, AgentArray& actions);
  /// learner.network = set: one actor and one critic for every agent (networks of one group).
  bool shared_networks() const { return spa::shared_networks(cfg_); }
  const MiniBatch& mini_batch() const { return batch_in_; }

  nn::Network& actor() { return *actor_; }
  nn::Network& target_actor() { return *target_actor_; }
  /// Critic k (0; matd3 also 1) and its target network.
  nn::Network& critic(int k = 0) { return *critics_.at(k).net; }
  nn::Network& target_critic(int k = 0) { return *critics_.at(k).target; }
  nn::Network& critic2() { return critic(1); }
  nn::Network& target_critic2() { return target_critic(1); }
  bool twin_critics() const { return cfg_.base == BaseLearner::kMatd3; }
  Optimizer& actor_adam() { return *actor_adam_; }
  Optimizer& critic_adam(int k = 0) { return *critics_.at(k).adam; }
  const UpdateTrace& trace() const { return trace_; }
  const LearnerConfig& config() const { return cfg_; }
  /// Whether an update evaluates Q_mu (UpdateStats::q_mu_mean, UpdateTrace::q_mu): the dac
  /// actor loss needs it, learner.log_q_mu asks for it.
  bool evaluates_q_mu() const { return cfg_.actor_loss == ActorLoss::kDac || cfg_.log_q_mu; }

  /// Networks, target networks and optimiser states as named tensors under "learner.".
  void save(CheckpointWriter& out) const;
  /// Restores what save() wrote; std::invalid_argument naming the tensor when a shape differs.
  void load(const CheckpointReader& in);
  /// Only the networks and target networks of what save() wrote (train --init-from: another
  /// run's weights; the optimisers and matd3's delay start afresh). std::invalid_argument
  /// naming the tensor and both shapes when one differs; the learner is then unchanged.
  void load_weights(const CheckpointReader& in);

 private:
  struct Critic {
    std::unique_ptr<nn::Network> net, target;
    std::unique_ptr<Optimizer> adam;
    std::unique_ptr<nn::Tape> tape, target_tape, actor_tape;  // the critic step's, the target's, Q_pi's
  };
  void update_critics(Rng* noise_rng, UpdateStats& stats);
  const float* smooth_target_actions(const nn::Tensor3& next_actions, Rng& rng);
  void update_actors(UpdateStats& stats);
  // update_actors' three passes: the critic's input with pi (and mu) in each agent's own slot;
  // Q_pi, Q_mu, the DAC mask and alpha read off the critic into trace_; dL/d(pre-tanh output)
  struct QSums {
    double q = 0.0, q_mu = 0.0, mask = 0.0;
  };
  struct ActorLossSums {
    double clone = 0.0, preact = 0.0;
  };
  void put_actor_critic_input(const nn::Tensor3& pi, bool mu_half);
  QSums read_q(const nn::Tensor3& q, bool clone, bool dac, bool mu_half);
  ActorLossSums actor_pre_grad(const nn::Tensor3& pi, const nn::Tensor3& g_in, bool clone);
  /// Each network under its checkpoint name, with its optimiser (null for target networks).
  std::vector<std::tuple<std::string, nn::Network*, Optimizer*>> named_networks();

  LearnerConfig cfg_;
  std::int64_t n_, obs_dim_, act_dim_, batch_;
  const NetworkBackend& backend_;
  std::unique_ptr<nn::Network> actor_, target_actor_;
  std::unique_ptr<Optimizer> actor_adam_;
  std::vector<Critic> critics_;  // one; matd3 two
  std::int64_t updates_ = 0;     // matd3: updates so far (the actor steps on every d-th)
  UpdateStats last_actor_stats_; // matd3: what an update without an actor step repeats

  MiniBatch batch_in_;  // the mini-batch in the passes' layouts, allocated once
  nn::Tensor3 act_in_, grad_q_, grad_q_pi_, grad_actor_pre_;
  std::vector<float> next_actions_;
  std::vector<std::int64_t> indices_;
  std::unique_ptr<nn::Tape> target_actor_tape_, actor_tape_, act_tape_;
  UpdateTrace trace_;
};

}  // namespace spa
