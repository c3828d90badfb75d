#include "learn/mini_batch.hpp"

namespace spa {

MiniBatch::MiniBatch(std::int64_t n_, std::int64_t O_, std::int64_t A_, std::int64_t B_,
                     std::int64_t next_halves, std::int64_t actor_halves, bool mu_of_every_agent)
    : n(n_), O(O_), A(A_), B(B_) {
  const std::int64_t D = n * (O + A);
  critic_in.resize(n, B, D);
  actor_in.resize(n, B, O);
  target_actor_in.resize(n, n * B, O);
  next_critic_in.resize(n, next_halves * B, D);
  actor_q_in.resize(n, actor_halves * B, D);
  mu_own.resize(n, B, A);
  if (mu_of_every_agent) mu_all.resize(n, B, n * A);
  if (next_halves == 2) mu_next_own.resize(n, B, A);
  reward.resize(n * B);
  not_terminated.resize(n * B);
}

void MiniBatch::gather(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices) {
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t t = indices[i * B + b];
      nn::set_columns(critic_in, i, b, obs_col(0), buffer.obs(t), n * O);
      nn::set_columns(critic_in, i, b, action_col(0), buffer.actions(t), n * A);
      nn::set_columns(actor_in, i, b, 0, buffer.obs(t) + obs_col(i), O);
      for (std::int64_t j = 0; j < n; ++j)
        nn::set_columns(target_actor_in, j, i * B + b, 0, buffer.next_obs(t) + obs_col(j), O);
      for (std::int64_t half = 0; half * B < next_critic_in.rows; ++half)
        nn::set_columns(next_critic_in, i, half * B + b, obs_col(0), buffer.next_obs(t), n * O);
      nn::set_columns(mu_own, i, b, 0, buffer.mu_action(t) + i * A, A);
      if (mu_all.size() > 0) nn::set_columns(mu_all, i, b, 0, buffer.mu_action(t), n * A);
      if (mu_next_own.size() > 0)
        nn::set_columns(mu_next_own, i, b, 0, buffer.mu_next_action(t) + i * A, A);
      reward[i * B + b] = buffer.rewards(t)[i];
      not_terminated[i * B + b] = buffer.terminated(t) ? 0.0f : 1.0f;
    }
  }
}

}  // namespace spa
