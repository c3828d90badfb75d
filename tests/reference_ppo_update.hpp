#pragma once
// The PPO family's update written the plain way, in LibTorch: per network group its own
// torch::nn modules (one group for shared parameters, one per agent otherwise) and one
// torch::optim::Adam over the policy's parameters and its log-std, torch.distributions-style
// log-probabilities, the squashed entropy by autograd through the reparameterised draw, GAE as a
// loop over the steps, MAPPO's ValueNorm, torch::nn::utils::clip_grad_norm_. It is the statement
// to read against CleanRL's ppo_continuous_action.py and MAPPO's r_mappo.py; ppo_learner.cpp is
// the one that runs, and tests/ppo_learner_test.cpp checks that the two agree. A test source.

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "spa/core/types.hpp"
#include "spa/learn/algorithm_registry.hpp"
#include "spa/learn/ppo_config.hpp"
#include "spa/learn/ppo_rollout.hpp"

namespace spa {

class PpoLearner;

/// One network group's modules: the policy's mean network without its output tanh, its log-std
/// [A], and the value function (its set encoder and head for MAPPO's set value, else `value`).
struct ReferencePpoGroup {
  torch::nn::Sequential policy_pre, value, encoder, head;
  torch::Tensor log_std;
  std::unique_ptr<torch::optim::Adam> policy_adam, value_adam;
};

class ReferencePpo {
 public:
  /// A copy of the fast learner's config, networks and log-std (Adam and the value normaliser
  /// start afresh: copy a learner that has not updated yet). `set` is the observation's slice of
  /// neighbour records under learner.network = set (MAPPO's set value).
  ReferencePpo(PpoLearner& fast, const PpoConfig& cfg, ValueInput value_input, int agents, const Slice& set = {});

  /// PpoLearner::update(rollout, minibatches): GAE, ValueNorm, the advantages' normalisation
  /// and the epochs, on its own copy of the rollout.
  void update(PpoRollout rollout, const std::vector<std::vector<std::vector<std::int64_t>>>& minibatches);

  std::vector<ReferencePpoGroup>& groups() { return groups_; }
  /// The value normaliser of group g: (mean, var).
  std::pair<double, double> value_norm(int g) const;

 private:
  torch::Tensor policy_input(const torch::Tensor& obs) const;   // [R, n, O] -> [R, n, D_pi]
  torch::Tensor value_of(ReferencePpoGroup& g, const torch::Tensor& obs, const torch::Tensor& ids,
                         const torch::Tensor& agents) const;    // V of the rows of `agents`
  PpoConfig cfg_;
  ValueInput value_input_;
  int n_, obs_dim_, act_dim_;
  Slice set_;
  std::vector<ReferencePpoGroup> groups_;
  std::vector<double> norm_mean_, norm_mean_sq_, norm_debias_;
};

}  // namespace spa
