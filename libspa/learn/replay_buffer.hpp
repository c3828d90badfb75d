#pragma once
// The replay buffer D of Algorithm 1: a ring of transitions in contiguous storage, one array per
// field with all agents of a step in one row, so that a mini-batch is gathered by row copies.
//
// o' is not stored twice: within an episode o'_t is o_{t+1}, the next row's observation, so a
// row keeps only a link to it; only the o' that ends an episode (or that the next row does not
// continue) is copied, into a queue of its own. That saves the o' column of nearly every row (the memory
// is in docs/performance.md), with the same values bit for bit. The queue holds one entry per such row
// still stored (about one per episode), in row order: an entry leaves when its row is
// overwritten, so its memory follows the episodes in the buffer, not the episodes ever played.
//
// Besides (o, a, r, o', terminated, truncated) each transition keeps mu(o) and mu(o'): the
// sub-optimal policy is a pure, deterministic function of one observation, so evaluating it once
// when the transition is stored gives the same values the update would compute, at a fraction of
// the cost (the update would otherwise run mu on 2 x n x batch observations every 4 steps).
//
// A buffer made with neighbours = k > 0 also keeps, for o and for o', who is in each of the k
// neighbour records of every agent's observation (MultiAgentEnv::observed_neighbours): the set
// critic reads those agents' actions. One byte each, -1 for padding.

#include <cstdint>
#include <memory>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/core/types.hpp"

namespace spa {

class ReplayBuffer {
 public:
  /// The most agents a buffer keeping neighbour ids holds: the ids are kept in a byte.
  static constexpr int kMaxAgentsWithNeighbours = 127;

  /// capacity in transitions; shapes per agent. Storage is reserved, not touched: resident
  /// memory grows as the buffer fills. Throws std::invalid_argument on non-positive sizes.
  /// neighbours: records per agent of the observations' neighbour set to keep ids of (0: none).
  ReplayBuffer(std::int64_t capacity, int num_agents, int obs_dim, int act_dim,
               int neighbours = 0);

  /// Stores one transition; the oldest is overwritten once the buffer is full.
  /// obs, next_obs [n, obs_dim]; actions, mu_action, mu_next_action [n, act_dim]; rewards [n];
  /// with neighbours = k: ids, next_ids [n * k] of obs and next_obs (indices < n, or -1).
  void add(const AgentArray& obs, const AgentArray& actions, const Eigen::ArrayXd& rewards,
           const AgentArray& next_obs, const AgentArray& mu_action,
           const AgentArray& mu_next_action, bool terminated, bool truncated,
           const std::vector<int>* ids = nullptr, const std::vector<int>* next_ids = nullptr);

  /// Independent uniform indices for every agent (Algorithm 1: each agent samples its own
  /// mini-batch): out[i * batch + b] is agent i's b-th transition. Needs size() >= 1.
  void sample_indices(Rng& rng, int batch, std::vector<std::int64_t>& out) const;

  std::int64_t capacity() const { return capacity_; }
  std::int64_t size() const { return size_; }
  int num_agents() const { return n_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  int neighbours() const { return k_; }

  // rows of transition t: all agents in a row, agent i at offset i * dim
  const float* obs(std::int64_t t) const { return obs_.get() + t * n_ * obs_dim_; }
  const float* next_obs(std::int64_t t) const {
    const std::int64_t r = next_row_[t];
    if (r == kContinues) return obs((t + 1) % capacity_);
    if (r == kPending) return pending_.data();
    return end_obs_.data() + end_slot(r) * n_ * obs_dim_;
  }
  const float* actions(std::int64_t t) const { return act_.get() + t * n_ * act_dim_; }
  const float* mu_action(std::int64_t t) const { return mu_.get() + t * n_ * act_dim_; }
  const float* mu_next_action(std::int64_t t) const { return mu_next_.get() + t * n_ * act_dim_; }
  const float* rewards(std::int64_t t) const { return rew_.get() + t * n_; }
  /// [n * k] neighbour ids of o_t and of o'_t (neighbours() > 0 only)
  const std::int8_t* neighbour_ids(std::int64_t t) const { return ids_.get() + t * n_ * k_; }
  const std::int8_t* next_neighbour_ids(std::int64_t t) const { return next_ids_.get() + t * n_ * k_; }
  bool terminated(std::int64_t t) const { return term_[t] != 0; }
  bool truncated(std::int64_t t) const { return trunc_[t] != 0; }

  /// The fields as (name, pointer, bytes in use), for checkpoints.
  struct Field {
    const char* name;
    void* data;
    std::size_t bytes;
  };
  std::vector<Field> fields();
  std::int64_t next_index() const { return next_; }
  /// The counters that, with fields(), make up the buffer's state (checkpoints store them).
  std::vector<std::int64_t> layout() const;
  /// Restores layout() (checkpoint restore; the caller then fills fields()). Throws
  /// std::invalid_argument when the counters do not fit this buffer.
  void restore_layout(const std::vector<std::int64_t>& layout);

  /// Bytes of the per-row storage at full capacity (the queue of episode-ending o' comes on top:
  /// one observation row per episode end among the stored rows).
  std::size_t bytes_at_capacity() const;
  /// Episode-ending o' held now, and the rows the queue has room for before it grows.
  std::int64_t end_rows() const { return end_end_ - end_begin_; }
  std::int64_t end_slots() const { return end_slots_; }

 private:
  std::int64_t capacity_;
  int n_, obs_dim_, act_dim_, k_;
  // next_row_[t]: where o'_t is: the sequence number of its entry in the end queue, or
  static constexpr std::int64_t kContinues = -1;  ///< obs of row t + 1 (the episode went on)
  static constexpr std::int64_t kPending = -2;    ///< pending_: row t is the newest, unresolved
  static constexpr std::int64_t kMinEndSlots = 256;
  // entry number `seq` of the end queue lives in slot (seq - end_base_) mod end_slots_
  std::int64_t end_slot(std::int64_t seq) const { return (seq - end_base_) & (end_slots_ - 1); }
  std::int64_t push_end_row(const float* row);
  // re-lays the queue out in `slots` slots (a power of two >= end_rows()), oldest entry first
  void relayout_end_rows(std::int64_t slots);

  std::int64_t size_ = 0;
  std::int64_t next_ = 0;
  std::int64_t end_begin_ = 0;     ///< sequence number of the oldest end entry still in use
  std::int64_t end_end_ = 0;       ///< sequence number of the next end entry
  std::int64_t end_base_ = 0;      ///< the sequence number that lives in slot 0
  std::int64_t end_slots_ = kMinEndSlots;  ///< rows of end_obs_, a power of two
  std::int64_t pending_slot_ = -1; ///< the row whose o' is in pending_, or -1
  std::unique_ptr<float[]> obs_, act_, mu_, mu_next_, rew_;
  std::vector<float> end_obs_;     ///< the queue's slots, [end_slots_, n * obs_dim]
  std::unique_ptr<std::int64_t[]> next_row_;
  std::vector<float> pending_;
  std::vector<float> scratch_obs_, scratch_next_;  ///< add()'s conversions, reused
  std::unique_ptr<std::uint8_t[]> term_, trunc_;
  std::unique_ptr<std::int8_t[]> ids_, next_ids_;  ///< [capacity, n * k] (neighbours > 0 only)
};

}  // namespace spa
