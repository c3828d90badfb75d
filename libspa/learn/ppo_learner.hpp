#pragma once
// The PPO family's learner (MAPPO and IPPO; Schulman et al. 2017, Yu et al. 2022), over
// nn::Network like the DDPG family's: the networks come from learner.backend's runtime (the
// native layers with their own backward passes, or torch::nn modules and autograd), and each
// loss's gradient with respect to the network's output is computed here, in closed form, for
// both. ppo_run.cpp drives it; tests/reference_ppo_update.cpp states the same update plainly in
// LibTorch autograd.
//
// The policy is a tanh-squashed diagonal Gaussian: x = mu(o) + sigma eps, a = tanh(x), with a
// state-independent log-std per agent network (clamped to [ppo.log_std_min, log_std_max]). Its
// mean network is the DDPG family's tanh actor read before its tanh, so the deterministic policy
// tanh(mu(o)) is an actor like every other (evaluation, the exports, Python). The squash keeps
// every sample inside the action box, so no clipping hides a component from the gradient, and
// the entropy bonus is the squashed distribution's (its reparameterised estimate from the
// rollout's own draws), which is largest at a finite log-std: the bonus cannot drive the log-std
// of a component the env ignores up without bound (docs/learners.md, "PPO").
//
// Shapes: n agents, observations O, actions A; a rollout of T steps of B envs (ppo_rollout.hpp);
// a minibatch of R env steps, all n agents of each. Networks of G groups: G = 1 shared by every
// agent (ppo.share_parameters, and always under learner.network = set), G = n per agent. Each
// group's loss is the mean over the samples it sees (n R shared, R per agent).

#include <cstdint>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/core/types.hpp"
#include "spa/learn/algorithm_registry.hpp"
#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/learn_config.hpp"
#include "spa/learn/network_backend.hpp"
#include "spa/learn/ppo_config.hpp"
#include "spa/learn/ppo_rollout.hpp"
#include "spa/learn/trained_policy.hpp"
#include "spa/nn/flat_adam.hpp"
#include "spa/nn/network.hpp"
#include "spa/nn/parameters.hpp"

namespace spa {

/// One update's means (over its E M minibatch steps and the agents) and diagnostics.
struct PpoStats {
  double policy_loss = 0.0;    ///< the clipped surrogate's loss, -mean min(ratio A, clip(ratio) A)
  double value_loss = 0.0;     ///< the value loss (clipped, Huber or squared), before value_coef
  double entropy = 0.0;        ///< the squashed distribution's entropy estimate, per agent-step
  double approx_kl = 0.0;      ///< mean (ratio - 1) - log ratio (Schulman's k3 estimator)
  double clip_fraction = 0.0;  ///< fraction of samples with |ratio - 1| > clip
  double explained_variance = 0.0;  ///< 1 - Var(return - V) / Var(return) over the rollout, before the epochs
  double log_std_mean = 0.0, log_std_max = 0.0;  ///< over every group and component, after the update
  double actor_grad_norm = 0.0, critic_grad_norm = 0.0;  ///< mean over steps and groups, before clipping
  double lr = 0.0;             ///< the policy's learning rate of this update
};

class PpoLearner {
 public:
  /// Networks sized from the env's spaces, initial weights (policy, then value) from init_rng.
  /// value_input: MAPPO's joint or IPPO's own observation. learner.network = set needs
  /// neighbour_set (the observation's slice of records) for MAPPO's value.
  PpoLearner(const PpoConfig& ppo, const LearnerConfig& learner, ValueInput value_input, int num_agents,
             int obs_dim, int act_dim, Rng& init_rng, const Slice& neighbour_set = {});

  /// The rollout's step t: samples every agent's action from slot t's observations (eps drawn
  /// from rng, env by env, agent by agent, component by component), writes pre, eps and logp at
  /// t and the actions a = tanh(x) [B, n, A] the envs take, and V at t (value_raw and value).
  void act(PpoRollout& r, std::int64_t t, Rng& rng, double* actions);
  /// V in return units of slot t's observations into r.value (the bootstrap slot T).
  void bootstrap_values(PpoRollout& r, std::int64_t t);
  /// V in return units of `count` env steps' observations [count, n, O] (and their neighbour ids
  /// [count, n, k]) into out [count, n]: the truncated episodes' last observations.
  void values(const float* obs, const std::int32_t* ids, std::int64_t count, float* out);

  /// GAE, the value normaliser's update, the advantages' normalisation, then E epochs of M
  /// minibatches (shuffled with sample_rng) of the clipped surrogate and the value loss.
  /// lr_scale multiplies both learning rates (the linear decay).
  PpoStats update(PpoRollout& r, Rng& sample_rng, double lr_scale = 1.0);
  /// The same epochs over minibatches given as env-step indices [E][M][R] into the rollout
  /// (the reference test's), after the same GAE and normalisations.
  PpoStats update(PpoRollout& r, const std::vector<std::vector<std::vector<std::int64_t>>>& minibatches,
                  double lr_scale = 1.0);

  /// The deterministic policy tanh(mu(o)) as plain weights: the mean network, one group when
  /// shared; with ppo.agent_id, per-agent networks whose first-layer biases hold the id's weights.
  ActorWeights actor_weights() const;
  nn::Network& actor() { return *actor_; }
  nn::Network& critic() { return *critic_; }
  const nn::Network& actor() const { return *actor_; }
  const nn::Network& critic() const { return *critic_; }
  /// [G, A], the log-std of each group's Gaussian.
  nn::Parameters& log_std() { return log_std_; }
  const std::vector<ValueNorm>& value_norms() const { return value_norms_; }
  std::int64_t policy_groups() const { return actor_->params().groups(); }
  std::int64_t value_dim() const { return value_dim_; }
  std::int64_t policy_dim() const { return policy_dim_; }

  /// The networks, log-std, their Adam states and the value normalisers under "ppo.".
  void save(CheckpointWriter& out) const;
  void load(const CheckpointReader& in);
  /// The networks, log-std and value normalisers of another run (--init-from); optimisers start
  /// afresh. std::invalid_argument naming the tensor when a shape differs (nothing changed then).
  void load_weights(const CheckpointReader& in);

 private:
  struct MinibatchSums;
  void put_policy_row(const float* step_obs, std::int64_t i, float* row) const;
  void put_value_row(const float* step_obs, const std::int32_t* step_ids, std::int64_t i, float* row) const;
  /// gather minibatch `steps` (env-step indices t B + b) into the policy and value inputs
  void gather(const PpoRollout& r, const std::vector<std::int64_t>& steps);
  void policy_step(const PpoRollout& r, const std::vector<std::int64_t>& steps, MinibatchSums& sums);
  void value_step(const PpoRollout& r, const std::vector<std::int64_t>& steps, MinibatchSums& sums);
  void prepare(PpoRollout& r);
  PpoStats epochs(PpoRollout& r, const std::vector<std::vector<std::vector<std::int64_t>>>& minibatches,
                  double lr_scale);
  /// per group g: the global gradient norm over net's group-g gradients (and extra's row g);
  /// scaled to ppo.max_grad_norm when above it; returns the mean norm before clipping
  double clip_groups(nn::Network& net, nn::Parameters* extra);
  std::vector<std::tuple<std::string, nn::Parameters*, Optimizer*>> named_parameters();

  PpoConfig cfg_;
  LearnerConfig lc_;
  ValueInput value_input_;
  std::int64_t n_, obs_dim_, act_dim_;
  std::int64_t policy_dim_, value_dim_;
  Slice set_;  // the observation's neighbour records (MAPPO's set value); members 0: none
  const NetworkBackend& backend_;
  std::unique_ptr<nn::Network> actor_, critic_;
  nn::Parameters log_std_;
  std::unique_ptr<Optimizer> actor_adam_, critic_adam_, log_std_adam_;
  std::vector<ValueNorm> value_norms_;  // one per value group

  nn::Tensor3 act_in_, value_in_, grad_mu_, grad_v_;
  std::unique_ptr<nn::Tape> act_tape_, value_tape_, actor_tape_, critic_tape_;
  std::vector<std::int64_t> order_;
};

/// log N(x; mu, exp(log_std)) summed over `dim` components, in the order the learner sums it.
float gaussian_log_prob(const float* x, const float* mu, const float* log_std, std::int64_t dim);

}  // namespace spa
