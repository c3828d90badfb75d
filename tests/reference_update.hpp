#pragma once
// The learner's update (SPEC 7) written the plain way: per agent its own torch::nn modules and
// torch::optim::Adam, autograd, one loop over the agents. It is the statement to check against
// the paper; learner.hpp's Learner is the one that runs, and tests/learner_test.cpp shows that
// the two agree. A test source (it includes torch), also built into learn_benchmark.

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/learn/learn_config.hpp"
#include "spa/learn/replay_buffer.hpp"

namespace spa {

class Learner;

/// Agent i's networks and optimisers. The actors are kept without their output tanh, so that
/// the pre-activation the optional penalty reads is at hand: pi_i = tanh(actor_pre(o_i)).
struct ReferenceAgent {
  torch::nn::Sequential actor_pre, critic, target_actor_pre, target_critic;
  torch::nn::Sequential critic2, target_critic2;  ///< matd3 only
  std::unique_ptr<torch::optim::Adam> actor_adam, critic_adam, critic2_adam;
  /// Each network's gradient of its last step, after clipping, flattened in parameters()
  /// order; kept only under ReferenceOptions::keep_gradients.
  torch::Tensor actor_grad, critic_grad, critic2_grad;
};

struct ReferenceOptions {
  /// alpha_i enters the actor loss as a number (SPEC 7); false lets its gradient through, which
  /// a test uses to show that detaching it matters.
  bool detach_alpha = true;
  /// Keep every step's gradients (ReferenceAgent::*_grad): a copy per step, so off when timing.
  bool keep_gradients = false;
};

class ReferenceLearner {
 public:
  /// A copy of the fast learner's config and networks, so that the two can be compared update
  /// by update. The Adam states and matd3's update count start afresh: copy a learner that has
  /// not updated yet.
  explicit ReferenceLearner(Learner& fast, ReferenceOptions options = {});

  /// The update of Learner::update(buffer, indices, noise_rng): indices [n * batch], agent i's
  /// sample b at i * batch + b; matd3's smoothing noise drawn from noise_rng in the fast
  /// learner's order, so that generators in the same state give both the same noise
  /// (std::invalid_argument when it is needed and null). Returns whether the actors and the
  /// target networks stepped (matd3's policy delay).
  bool update(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
              Rng* noise_rng = nullptr);

  std::vector<ReferenceAgent>& agents() { return agents_; }

 private:
  LearnerConfig cfg_;
  ReferenceOptions options_;
  int n_, obs_dim_, act_dim_;
  std::int64_t updates_ = 0;  // matd3: the actor steps on every policy_delay-th update
  std::vector<ReferenceAgent> agents_;
};

/// learner.network = set's networks, shared by all agents: the actor without its output tanh
/// (pi = tanh(actor_pre(o_i))), and each critic as its per-record encoder and its MLP.
struct ReferenceSetNets {
  torch::nn::Sequential actor_pre, target_actor_pre;
  torch::nn::Sequential encoder, head, target_encoder, target_head;
  torch::nn::Sequential encoder2, head2, target_encoder2, target_head2;  ///< matd3 only
  std::unique_ptr<torch::optim::Adam> actor_adam, critic_adam, critic2_adam;
  /// Each network's gradient of its last step, after clipping, flattened in parameters()
  /// order (a critic: its encoder's, then its MLP's); under ReferenceOptions::keep_gradients.
  torch::Tensor actor_grad, critic_grad, critic2_grad;
};

/// The update of a Learner with learner.network = set, written the plain way: torch modules
/// shared by every agent, each critic input built from the buffer's rows and neighbour ids,
/// each loss the mean over the agents of SPEC 7's per-agent loss, autograd, one Adam step per
/// network. Same contract as ReferenceLearner.
class ReferenceSetLearner {
 public:
  explicit ReferenceSetLearner(Learner& fast, ReferenceOptions options = {});
  bool update(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
              Rng* noise_rng = nullptr);
  ReferenceSetNets& nets() { return nets_; }

 private:
  LearnerConfig cfg_;
  ReferenceOptions options_;
  int n_, obs_dim_, act_dim_, k_, S_, offset_;
  std::int64_t updates_ = 0;
  ReferenceSetNets nets_;
};

}  // namespace spa
