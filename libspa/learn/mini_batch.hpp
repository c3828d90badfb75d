#pragma once
// One update's mini-batches in the layouts of the learner's network passes. Each agent samples
// its own mini-batch (Algorithm 1), so every tensor is agent-major: [n, rows, features], agent
// i's samples in group i. A critic's input row is (o_0 .. o_{n-1}, a_0 .. a_{n-1}); the learner
// writes actions into it by agent slot (action_col), never by offset arithmetic of its own.

#include <cstdint>
#include <vector>

#include "learn/replay_buffer.hpp"
#include "nn/tensor.hpp"

namespace spa {

struct MiniBatch {
  /// n agents, observations O, actions A, B samples per agent; next_halves 1 or 2 (SPA's two
  /// target candidates: then mu_next_own is gathered), actor_halves 1 or 2 (Q_pi, and Q_mu when
  /// it is evaluated); mu_of_every_agent: gather mu_all (Q_mu with mu in every agent's slot).
  MiniBatch(std::int64_t n, std::int64_t O, std::int64_t A, std::int64_t B,
            std::int64_t next_halves, std::int64_t actor_halves, bool mu_of_every_agent);

  /// Fills every field from the buffer; indices [n * B], agent i's sample b at i * B + b.
  void gather(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices);

  std::int64_t obs_col(std::int64_t j) const { return j * O; }       ///< o_j in a critic row
  std::int64_t action_col(std::int64_t j) const { return n * O + j * A; }  ///< a_j there

  std::int64_t n, O, A, B;
  nn::Tensor3 critic_in;        ///< [n, B, D]          (o, a) from the buffer, D = n (O + A)
  nn::Tensor3 actor_in;         ///< [n, B, O]          o_i
  nn::Tensor3 target_actor_in;  ///< [n_j, n B, O]      group j: o'_j of every agent's samples
  nn::Tensor3 next_critic_in;   ///< [n, halves B, D]   o' in each half; actions: the learner's
  nn::Tensor3 actor_q_in;       ///< [n, halves B, D]   the actor pass's critic input (learner)
  nn::Tensor3 mu_own;           ///< [n, B, A]          mu(o_i)
  nn::Tensor3 mu_all;           ///< [n, B, n A]        mu(o_j) for every j (else empty)
  nn::Tensor3 mu_next_own;      ///< [n, B, A]          mu(o'_i) (SPA's target; else empty)
  std::vector<float> reward;          ///< [n B]  r_i
  std::vector<float> not_terminated;  ///< [n B]  0 where terminated (a timeout bootstraps)
};

}  // namespace spa
