#pragma once
// The PPO family's config section ("ppo"): MAPPO and IPPO (ppo_learner.hpp). Its own section,
// not fields of "learner", because PPO's published hyper-parameters differ from DDPG's in every
// name the two would share (gamma 0.99 vs 0.95, learning rate 7e-4 vs 1e-3, two hidden layers
// vs three, Adam eps 1e-5 vs 1e-8, a gradient clip of 10 vs none): each family keeps its own
// defaults, and a field of the other family's section set explicitly draws a warning. The
// defaults are MAPPO's simple_spread configuration (marlbenchmark/on-policy,
// train_mpe_spread.sh: 128 rollout envs of 25 steps, lr 7e-4, 10 epochs, one minibatch, hidden
// 64, value normalisation, gamma 0.99, lambda 0.95, clip 0.2, entropy 0.01). The network kind
// and the runtime are the learner section's (learner.network, learner.set_encoder,
// learner.backend). Torch-free.

#include <vector>

#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"

namespace spa {

struct PpoConfig {
  int num_envs = 128;      ///< B, environments stepped together in a rollout
  int rollout_steps = 25;  ///< T, steps of every environment per rollout (one update each)
  int epochs = 10;         ///< E, passes over a rollout per update
  int minibatches = 1;     ///< M, minibatches per epoch: T B must be a multiple of M
  double gamma = 0.99;     ///< discount per env step, dimensionless
  double gae_lambda = 0.95;  ///< GAE's lambda, in (0, 1]
  double clip = 0.2;         ///< the surrogate's ratio clip epsilon, > 0
  /// the value loss's clip around the rollout's own prediction, in normalised value units
  /// (MAPPO clips with the surrogate's 0.2); 0 = off
  double value_clip = 0.2;
  /// Huber loss threshold of the value loss, in normalised value units (MAPPO's 10); 0: the
  /// squared error e^2 / 2
  double huber_delta = 10.0;
  double value_coef = 1.0;     ///< weight of the value loss (its own optimiser: a scale only)
  double entropy_coef = 0.01;  ///< weight of the entropy bonus (of the squashed distribution)
  double actor_lr = 7e-4;      ///< Adam learning rate of the policy (and its log-std)
  double critic_lr = 7e-4;     ///< Adam learning rate of the value function
  double adam_eps = 1e-5;      ///< Adam denominator epsilon (MAPPO's and CleanRL's 1e-5)
  /// both learning rates decay linearly to 0 at train.env_steps (which must then be set)
  bool lr_decay = false;
  /// max global gradient norm of each network per update step (the policy's with its log-std);
  /// 0 = off
  double max_grad_norm = 10.0;
  bool value_norm = true;      ///< learn V in running-normalised return units (MAPPO's ValueNorm)
  bool advantage_norm = true;  ///< advantages normalised over the rollout before the epochs
  std::vector<int> actor_hidden = {64, 64};   ///< hidden layer widths of the policy (tanh)
  std::vector<int> critic_hidden = {64, 64};  ///< hidden layer widths of the value function (tanh)
  /// one policy and one value function for every agent (learner.network = mlp); false: per agent
  /// its own (learner.network = set always shares)
  bool share_parameters = true;
  /// shared networks: append agent i's one-hot id to its inputs (exports fold it into per-agent
  /// first-layer biases)
  bool agent_id = false;
  /// the Gaussian's state-independent log-std (pre-tanh units): its start, and the bounds each
  /// step clamps it to
  double log_std_init = 0.0;
  double log_std_min = -5.0;
  double log_std_max = 1.0;

  /// Throws std::invalid_argument naming "ppo.<field>", its value and what was expected.
  void validate() const;
  /// The reference table's rows of section "ppo" (declared once, in ppo_config.cpp).
  std::vector<FieldRow> fields() const;
  /// T B: env steps per rollout.
  std::int64_t rollout_env_steps() const { return static_cast<std::int64_t>(num_envs) * rollout_steps; }
};

/// The checks of the ppo section against the train section (the learning-rate decay needs a
/// budget in env steps): std::invalid_argument naming the fields. `on_policy`: the algorithm
/// reads the ppo section (else nothing is checked).
void validate_with_train(const PpoConfig& ppo, std::int64_t train_env_steps, bool on_policy);

/// JSON round trip; from_json rejects unknown keys and wrong types (section "ppo").
void to_json(Json& j, const PpoConfig& c);
void from_json(const Json& j, PpoConfig& c);

}  // namespace spa
