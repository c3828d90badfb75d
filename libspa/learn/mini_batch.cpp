#include "spa/learn/mini_batch.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace spa {

MiniBatch::MiniBatch(std::int64_t n_agents, std::int64_t obs, std::int64_t act, std::int64_t batch_size,
                     std::int64_t next_halves, std::int64_t actor_halves, bool mu_of_every_agent,
                     Slice neighbour_set)
    : agents(n_agents), obs_dim(obs), act_dim(act), batch(batch_size), records(neighbour_set.members),
      record_size(neighbour_set.members > 0 ? neighbour_set.member_size() : 0), set_offset(neighbour_set.offset) {
  const auto [n, O, A, B, k, S] = dims();
  const std::int64_t D = set_layout() ? O + A + k * (S + A) : n * (O + A);
  critic_in.resize(n, B, D);
  actor_in.resize(n, B, O);
  if (set_layout())
    target_actor_in.resize(n, B * (k + 1), O);
  else
    target_actor_in.resize(n, n * B, O);
  next_critic_in.resize(n, next_halves * B, D);
  actor_q_in.resize(n, actor_halves * B, D);
  mu_own.resize(n, B, A);
  if (mu_of_every_agent) mu_all.resize(n, B, n * A);
  if (next_halves == 2) mu_next_own.resize(n, B, A);
  reward.resize(n * B);
  not_terminated.resize(n * B);
  if (set_layout()) {
    ids.resize(n * B * k);
    next_ids.resize(n * B * k);
  }
}

void MiniBatch::gather(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices) {
  const auto [n, O, A, B, k, S] = dims();
  if (set_layout() && buffer.neighbours() != k)
    throw std::invalid_argument("MiniBatch: the set critic reads " + std::to_string(k) +
                                " neighbour ids per agent, the buffer keeps " +
                                std::to_string(buffer.neighbours()));
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t t = indices[i * B + b];
      if (set_layout())
        gather_set_row(buffer, i, b, t);
      else
        gather_mlp_row(buffer, i, b, t);
      nn::set_columns(mu_own, i, b, 0, buffer.mu_action(t) + i * A, A);
      if (mu_all.size() > 0) nn::set_columns(mu_all, i, b, 0, buffer.mu_action(t), n * A);
      if (mu_next_own.size() > 0)
        nn::set_columns(mu_next_own, i, b, 0, buffer.mu_next_action(t) + i * A, A);
      reward[i * B + b] = buffer.rewards(t)[i];
      not_terminated[i * B + b] = buffer.terminated(t) ? 0.0f : 1.0f;
    }
  }
}

void MiniBatch::gather_mlp_row(const ReplayBuffer& buffer, std::int64_t i, std::int64_t b,
                               std::int64_t t) {
  const auto [n, O, A, B, k, S] = dims();
  nn::set_columns(critic_in, i, b, 0, buffer.obs(t), n * O);
  nn::set_columns(critic_in, i, b, n * O, buffer.actions(t), n * A);
  nn::set_columns(actor_in, i, b, 0, buffer.obs(t) + i * O, O);
  for (std::int64_t j = 0; j < n; ++j)
    nn::set_columns(target_actor_in, j, i * B + b, 0, buffer.next_obs(t) + j * O, O);
  for (std::int64_t half = 0; half * B < next_critic_in.rows; ++half)
    nn::set_columns(next_critic_in, i, half * B + b, 0, buffer.next_obs(t), n * O);
}

void MiniBatch::gather_set_row(const ReplayBuffer& buffer, std::int64_t i, std::int64_t b,
                               std::int64_t t) {
  const auto [n, O, A, B, k, S] = dims();
  zeros_.resize(static_cast<std::size_t>(std::max(O, A)), 0.0f);
  // a critic row of agent i from its observation row o_i, its ids and the agents' actions
  // (null: zeros, for the learner to fill)
  auto critic_row = [&](nn::Tensor3& dst, std::int64_t row, const float* o_i,
                        const std::int8_t* id, const float* actions) {
    nn::set_columns(dst, i, row, 0, o_i, O);
    nn::set_columns(dst, i, row, O, actions ? actions + i * A : zeros_.data(), A);
    for (std::int64_t s = 0; s < k; ++s) {
      nn::set_columns(dst, i, row, record_col(s), o_i + set_offset + s * S, S);
      const bool present = id[s] >= 0 && actions;
      nn::set_columns(dst, i, row, record_col(s) + S, present ? actions + id[s] * A : zeros_.data(), A);
    }
  };
  const float* o_i = buffer.obs(t) + i * O;
  const float* next = buffer.next_obs(t);
  std::int8_t* id = ids.data() + (i * B + b) * k;
  std::int8_t* next_id = next_ids.data() + (i * B + b) * k;
  std::copy_n(buffer.neighbour_ids(t) + i * k, k, id);
  std::copy_n(buffer.next_neighbour_ids(t) + i * k, k, next_id);
  critic_row(critic_in, b, o_i, id, buffer.actions(t));
  nn::set_columns(actor_in, i, b, 0, o_i, O);
  const std::int64_t base = b * (k + 1);
  nn::set_columns(target_actor_in, i, base, 0, next + i * O, O);
  for (std::int64_t s = 0; s < k; ++s)
    nn::set_columns(target_actor_in, i, base + 1 + s, 0,
                    next_id[s] >= 0 ? next + next_id[s] * O : zeros_.data(), O);
  for (std::int64_t half = 0; half * B < next_critic_in.rows; ++half)
    critic_row(next_critic_in, half * B + b, next + i * O, next_id, nullptr);
}

void MiniBatch::put_own_action(nn::Tensor3& dst, std::int64_t i, std::int64_t row, const float* a) const {
  nn::set_columns(dst, i, row, own_action_col(i), a, act_dim);
}

void MiniBatch::put_next_actions(const float* a, nn::Tensor3& next_in) const {
  const auto [n, O, A, B, k, S] = dims();
  const std::int64_t R = next_in.rows;
  for (std::int64_t i = 0; i < n; ++i)
    for (std::int64_t row = 0; row < R; ++row) {
      const std::int64_t b = row % B;
      if (!set_layout()) {
        // a'_j = pi'_j(o'_j) at target_actor_in's row (j, i B + b)
        for (std::int64_t j = 0; j < n; ++j)
          nn::set_columns(next_in, i, row, n * O + j * A, a + (j * n * B + i * B + b) * A, A);
        continue;
      }
      const float* own = a + (i * B * (k + 1) + b * (k + 1)) * A;
      nn::set_columns(next_in, i, row, O, own, A);
      const std::int8_t* id = next_ids.data() + (i * B + b) * k;
      for (std::int64_t s = 0; s < k; ++s)
        if (id[s] >= 0) nn::set_columns(next_in, i, row, record_col(s) + S, own + (1 + s) * A, A);
    }
}

void MiniBatch::put_mu_of_every_agent(nn::Tensor3& dst, std::int64_t i, std::int64_t row,
                                      std::int64_t b) const {
  const auto [n, O, A, B, k, S] = dims();
  if (!set_layout()) {
    nn::set_columns(dst, i, row, n * O, mu_all.row(i, b), n * A);
    return;
  }
  nn::set_columns(dst, i, row, O, mu_all.row(i, b) + i * A, A);
  const std::int8_t* id = ids.data() + (i * B + b) * k;
  for (std::int64_t s = 0; s < k; ++s)
    if (id[s] >= 0) nn::set_columns(dst, i, row, record_col(s) + S, mu_all.row(i, b) + id[s] * A, A);
}

}  // namespace spa
