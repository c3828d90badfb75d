#pragma once
// The replay buffer D of Algorithm 1: a ring of transitions in contiguous storage, one array per
// field with all agents of a step in one row, so that a mini-batch is gathered by row copies.
//
// Besides (o, a, r, o', terminated, truncated) each transition keeps mu(o) and mu(o'): the
// sub-optimal policy is a pure, deterministic function of one observation, so evaluating it once
// when the transition is stored gives the same values the update would compute, at a fraction of
// the cost (the update would otherwise run mu on 2 x n x batch observations every 4 steps).

#include <cstdint>
#include <memory>
#include <vector>

#include "core/rng.hpp"
#include "core/types.hpp"

namespace spa {

class ReplayBuffer {
 public:
  /// capacity in transitions; shapes per agent. Storage is reserved, not touched: resident
  /// memory grows as the buffer fills. Throws std::invalid_argument on non-positive sizes.
  ReplayBuffer(std::int64_t capacity, int num_agents, int obs_dim, int act_dim);

  /// Stores one transition; the oldest is overwritten once the buffer is full.
  /// obs, next_obs [n, obs_dim]; actions, mu_action, mu_next_action [n, act_dim]; rewards [n].
  void add(const AgentArray& obs, const AgentArray& actions, const Eigen::ArrayXd& rewards,
           const AgentArray& next_obs, const AgentArray& mu_action,
           const AgentArray& mu_next_action, bool terminated, bool truncated);

  /// Independent uniform indices for every agent (Algorithm 1: each agent samples its own
  /// mini-batch): out[i * batch + b] is agent i's b-th transition. Needs size() >= 1.
  void sample_indices(Rng& rng, int batch, std::vector<std::int64_t>& out) const;

  std::int64_t capacity() const { return capacity_; }
  std::int64_t size() const { return size_; }
  int num_agents() const { return n_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }

  // rows of transition t: all agents in a row, agent i at offset i * dim
  const float* obs(std::int64_t t) const { return obs_.get() + t * n_ * obs_dim_; }
  const float* next_obs(std::int64_t t) const { return next_obs_.get() + t * n_ * obs_dim_; }
  const float* actions(std::int64_t t) const { return act_.get() + t * n_ * act_dim_; }
  const float* mu_action(std::int64_t t) const { return mu_.get() + t * n_ * act_dim_; }
  const float* mu_next_action(std::int64_t t) const { return mu_next_.get() + t * n_ * act_dim_; }
  const float* rewards(std::int64_t t) const { return rew_.get() + t * n_; }
  bool terminated(std::int64_t t) const { return term_[t] != 0; }
  bool truncated(std::int64_t t) const { return trunc_[t] != 0; }

  /// The fields as (name, pointer, bytes of the first size() rows), for checkpoints.
  struct Field {
    const char* name;
    void* data;
    std::size_t bytes;
  };
  std::vector<Field> fields();
  std::int64_t next_index() const { return next_; }
  /// Makes the buffer hold `size` rows with the next write at `next` (checkpoint restore; the
  /// caller then fills fields()). Throws std::invalid_argument when they do not fit.
  void restore_layout(std::int64_t size, std::int64_t next);

  /// Bytes of storage in use at full capacity.
  std::size_t bytes_at_capacity() const;

 private:
  std::int64_t capacity_;
  int n_, obs_dim_, act_dim_;
  std::int64_t size_ = 0;
  std::int64_t next_ = 0;
  std::unique_ptr<float[]> obs_, next_obs_, act_, mu_, mu_next_, rew_;
  std::unique_ptr<std::uint8_t[]> term_, trunc_;
};

}  // namespace spa
