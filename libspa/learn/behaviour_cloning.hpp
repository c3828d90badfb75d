#pragma once
// Behaviour cloning (SPEC 7, the paper's BC baseline): each actor regresses mu's action on mu's
// own data, || pi_i(o_i) - mu(o_i) ||^2 with the same box distance as the cloning losses (the
// angle's difference wraps modulo 2; mu's angle lies anywhere in [-1, 1), and a plain difference
// would pull the actor across the box for two nearby headings either side of +-pi).

#include <cstdint>
#include <memory>
#include <vector>

#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/learn_config.hpp"
#include "spa/learn/replay_buffer.hpp"
#include "spa/learn/network_backend.hpp"
#include "spa/nn/flat_adam.hpp"
#include "spa/nn/network.hpp"

namespace spa {

class BehaviourCloning {
 public:
  BehaviourCloning(const LearnerConfig& cfg, int num_agents, int obs_dim, int act_dim,
                   Rng& init_rng);

  /// One regression step of every actor on its own mini-batch; returns the mean over agents of
  /// mean_b || pi_i(o_i) - mu(o_i) ||^2 before the step.
  double update(const ReplayBuffer& buffer, Rng& sample_rng);
  double update(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices);

  nn::Network& actor() { return *actor_; }
  Optimizer& adam() { return *adam_; }

  void save(CheckpointWriter& out) const;
  void load(const CheckpointReader& in);

 private:
  LearnerConfig cfg_;
  std::int64_t n_, obs_dim_, act_dim_, batch_;
  std::unique_ptr<nn::Network> actor_;  // made by learner.backend's runtime
  std::unique_ptr<Optimizer> adam_;
  nn::Tensor3 actor_in_, grad_out_, mu_;
  std::vector<std::int64_t> indices_;
  std::unique_ptr<nn::Tape> tape_;
};

}  // namespace spa
