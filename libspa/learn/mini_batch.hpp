#pragma once
// One update's mini-batches in the layouts of the learner's network passes. Each agent samples
// its own mini-batch (Algorithm 1), so every tensor is agent-major: [n, rows, features], agent
// i's samples in group i. The learner writes actions into a critic row by agent (put_own_action,
// put_next_actions, put_mu_of_every_agent), never by offset arithmetic of its own, so that it is
// written once for both critic layouts:
//   mlp (SPEC 7):  (o_0 .. o_{n-1}, a_0 .. a_{n-1}), D = n (O + A);
//   set:           (o_i, a_i, then per neighbour record s of o_i: the record (S values, its
//                  presence flag last) and a_{j(s)}, the action of the agent in it; zeros for
//                  padding), D = O + A + k (S + A). j(s) comes from the buffer's neighbour ids.

#include <cstdint>
#include <vector>

#include "spa/core/types.hpp"
#include "spa/learn/replay_buffer.hpp"
#include "spa/nn/tensor.hpp"

namespace spa {

struct MiniBatch {
  /// n agents, observations O, actions A, B samples per agent; next_halves 1 or 2 (SPA's two
  /// target candidates: then mu_next_own is gathered), actor_halves 1 or 2 (Q_pi, and Q_mu when
  /// it is evaluated); mu_of_every_agent: gather mu_all (Q_mu with mu in every agent's slot).
  /// neighbour_set: the observation's slice of neighbour records (members = k > 0) for the set
  /// layout; members = 0 for the mlp layout.
  MiniBatch(std::int64_t n, std::int64_t O, std::int64_t A, std::int64_t B,
            std::int64_t next_halves, std::int64_t actor_halves, bool mu_of_every_agent,
            Slice neighbour_set = {});

  /// Fills every field from the buffer; indices [n * B], agent i's sample b at i * B + b.
  void gather(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices);

  bool set_layout() const { return records > 0; }
  std::int64_t critic_dim() const { return critic_in.cols; }
  /// Where agent i's own action sits in its critic rows.
  std::int64_t own_action_col(std::int64_t i) const {
    return set_layout() ? obs_dim : agents * obs_dim + i * act_dim;
  }
  /// Writes agent i's own action `a` [A] into row `row` of its critic input `dst` (a tensor laid
  /// out like critic_in).
  void put_own_action(nn::Tensor3& dst, std::int64_t i, std::int64_t row, const float* a) const;
  /// Every agent's action in every row of next_critic_in from the target actor's output on
  /// target_actor_in (the same layout: a[group, row, A]).
  void put_next_actions(const float* a, nn::Tensor3& next_in) const;
  /// mu(o_j) of every agent j that agent i's row `row` (sample b) holds (mu_reference = all).
  void put_mu_of_every_agent(nn::Tensor3& dst, std::int64_t i, std::int64_t row, std::int64_t b) const;

  std::int64_t agents, obs_dim, act_dim, batch;  ///< n, O, A, B of the layouts above
  /// set layout: k records of S values each (presence flag last), at set_offset in o; 0 for mlp
  std::int64_t records = 0, record_size = 0, set_offset = 0;
  nn::Tensor3 critic_in;        ///< [n, B, D]          (o, a) from the buffer
  nn::Tensor3 actor_in;         ///< [n, B, O]          o_i
  /// mlp: [n_j, n B, O], group j: o'_j of every agent's samples (row i B + b);
  /// set: [n, B (k + 1), O], agent i's sample b at rows b (k + 1) + (0: o'_i, 1 + s: the agent
  /// in record s of o'_i; zeros for padding)
  nn::Tensor3 target_actor_in;
  nn::Tensor3 next_critic_in;   ///< [n, halves B, D]   o' in each half; actions: the learner's
  nn::Tensor3 actor_q_in;       ///< [n, halves B, D]   the actor pass's critic input (learner)
  nn::Tensor3 mu_own;           ///< [n, B, A]          mu(o_i)
  nn::Tensor3 mu_all;           ///< [n, B, n A]        mu(o_j) for every j (else empty)
  nn::Tensor3 mu_next_own;      ///< [n, B, A]          mu(o'_i) (SPA's target; else empty)
  std::vector<float> reward;          ///< [n B]  r_i
  std::vector<float> not_terminated;  ///< [n B]  0 where terminated (a timeout bootstraps)
  std::vector<std::int8_t> ids, next_ids;  ///< set layout: [n B k] neighbour ids of o_i, o'_i

 private:
  // the sizes under the layouts' letters, for the formulas of mini_batch.cpp
  struct Dims {
    std::int64_t n, O, A, B, k, S;
  };
  Dims dims() const { return {agents, obs_dim, act_dim, batch, records, record_size}; }
  std::int64_t record_col(std::int64_t s) const { return obs_dim + act_dim + s * (record_size + act_dim); }
  // the layout's part of agent i's sample b (transition t): observations and actions
  void gather_mlp_row(const ReplayBuffer& buffer, std::int64_t i, std::int64_t b, std::int64_t t);
  void gather_set_row(const ReplayBuffer& buffer, std::int64_t i, std::int64_t b, std::int64_t t);
  std::vector<float> zeros_;  // padding's observation and action
};

}  // namespace spa
