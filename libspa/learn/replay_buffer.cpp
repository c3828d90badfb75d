#include "spa/learn/replay_buffer.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>
#include <stdexcept>
#include <string>

namespace spa {

namespace {

void check_shape(const AgentArray& src, int rows, int cols, const char* what) {
  if (src.rows() != rows || src.cols() != cols)
    throw std::invalid_argument(std::string("ReplayBuffer::add: ") + what + " has shape [" +
                                std::to_string(src.rows()) + ", " + std::to_string(src.cols()) +
                                "], expected [" + std::to_string(rows) + ", " +
                                std::to_string(cols) + "]");
}

// writes one [rows, cols] double array, already shape-checked, as floats
void store_rows(const AgentArray& src, float* dst) {
  const double* s = src.data();
  for (Eigen::Index k = 0; k < src.size(); ++k) dst[k] = static_cast<float>(s[k]);
}

}  // namespace

ReplayBuffer::ReplayBuffer(std::int64_t capacity, int num_agents, int obs_dim, int act_dim,
                           int neighbours)
    : capacity_(capacity), n_(num_agents), obs_dim_(obs_dim), act_dim_(act_dim), k_(neighbours) {
  if (capacity < 1 || num_agents < 1 || obs_dim < 1 || act_dim < 1)
    throw std::invalid_argument("ReplayBuffer: capacity " + std::to_string(capacity) +
                                ", agents " + std::to_string(num_agents) + ", obs_dim " +
                                std::to_string(obs_dim) + ", act_dim " + std::to_string(act_dim) +
                                ": expected all >= 1");
  if (neighbours < 0 || (neighbours > 0 && num_agents > kMaxAgentsWithNeighbours))
    throw std::invalid_argument("ReplayBuffer: neighbours " + std::to_string(neighbours) + " for " +
                                std::to_string(num_agents) + " agents: expected >= 0, and at most " +
                                std::to_string(kMaxAgentsWithNeighbours) + " agents with neighbours");
  // new T[] without () leaves the pages untouched until written
  if (capacity > (std::int64_t{1} << 29))
    throw std::invalid_argument("ReplayBuffer: capacity " + std::to_string(capacity) +
                                ": expected at most 2^29 transitions");
  obs_.reset(new float[capacity * n_ * obs_dim_]);
  end_obs_.assign(static_cast<std::size_t>(end_slots_ * n_ * obs_dim_), 0.0f);
  next_row_.reset(new std::int64_t[capacity]);
  pending_.assign(static_cast<std::size_t>(n_) * obs_dim_, 0.0f);
  act_.reset(new float[capacity * n_ * act_dim_]);
  mu_.reset(new float[capacity * n_ * act_dim_]);
  mu_next_.reset(new float[capacity * n_ * act_dim_]);
  rew_.reset(new float[capacity * n_]);
  term_.reset(new std::uint8_t[capacity]);
  trunc_.reset(new std::uint8_t[capacity]);
  if (k_ > 0) {
    ids_.reset(new std::int8_t[capacity * n_ * k_]);
    next_ids_.reset(new std::int8_t[capacity * n_ * k_]);
  }
}

void ReplayBuffer::relayout_end_rows(std::int64_t slots) {
  const std::int64_t row = static_cast<std::int64_t>(n_) * obs_dim_;
  std::vector<float> out(static_cast<std::size_t>(slots * row));
  for (std::int64_t seq = end_begin_; seq < end_end_; ++seq)
    std::memcpy(out.data() + (seq - end_begin_) * row, end_obs_.data() + end_slot(seq) * row,
                sizeof(float) * row);
  end_obs_.swap(out);
  end_slots_ = slots;
  end_base_ = end_begin_;
}

std::int64_t ReplayBuffer::push_end_row(const float* row) {
  if (end_rows() == end_slots_) relayout_end_rows(2 * end_slots_);
  const std::int64_t seq = end_end_++;
  std::memcpy(end_obs_.data() + end_slot(seq) * n_ * obs_dim_, row, sizeof(float) * n_ * obs_dim_);
  return seq;
}

void ReplayBuffer::add(const AgentArray& obs, const AgentArray& actions,
                       const Eigen::ArrayXd& rewards, const AgentArray& next_obs,
                       const AgentArray& mu_action, const AgentArray& mu_next_action,
                       bool terminated, bool truncated, const std::vector<int>* ids,
                       const std::vector<int>* next_ids) {
  const std::int64_t t = next_;
  const std::size_t row_floats = static_cast<std::size_t>(n_) * obs_dim_;
  // every shape is checked before anything changes
  check_shape(obs, n_, obs_dim_, "obs");
  check_shape(next_obs, n_, obs_dim_, "next_obs");
  check_shape(actions, n_, act_dim_, "actions");
  check_shape(mu_action, n_, act_dim_, "mu_action");
  check_shape(mu_next_action, n_, act_dim_, "mu_next_action");
  if (rewards.size() != n_)
    throw std::invalid_argument("ReplayBuffer::add: rewards has " +
                                std::to_string(rewards.size()) + " entries, expected " +
                                std::to_string(n_));
  const auto id_count = static_cast<std::size_t>(n_) * k_;
  for (const std::vector<int>* v : {ids, next_ids}) {
    if (k_ == 0) break;
    if (!v || v->size() != id_count)
      throw std::invalid_argument("ReplayBuffer::add: expected " + std::to_string(id_count) +
                                  " neighbour ids for o and for o', got " +
                                  (v ? std::to_string(v->size()) : std::string("none")));
    for (int id : *v)
      if (id < -1 || id >= n_)
        throw std::invalid_argument("ReplayBuffer::add: neighbour id " + std::to_string(id) +
                                    ", expected -1 or an agent index below " + std::to_string(n_));
  }
  scratch_obs_.resize(row_floats);
  scratch_next_.resize(row_floats);
  store_rows(obs, scratch_obs_.data());
  store_rows(next_obs, scratch_next_.data());
  const std::vector<float>& o = scratch_obs_;

  // the previous row's o' is this row's o when the episode went on (bit for bit); else keep it
  if (pending_slot_ >= 0) {
    if (std::memcmp(pending_.data(), o.data(), sizeof(float) * row_floats) == 0)
      next_row_[pending_slot_] = kContinues;
    else
      next_row_[pending_slot_] = push_end_row(pending_.data());
    pending_slot_ = -1;
  }
  // row t's old transition leaves: its end entry, if it had one, is the oldest in the queue
  if (size_ == capacity_ && next_row_[t] >= 0) {
    assert(next_row_[t] == end_begin_);
    ++end_begin_;
  }
  std::memcpy(obs_.get() + t * n_ * obs_dim_, o.data(), sizeof(float) * row_floats);
  if (terminated || truncated) {
    next_row_[t] = push_end_row(scratch_next_.data());
  } else {
    pending_ = scratch_next_;
    next_row_[t] = kPending;
    pending_slot_ = t;
  }
  store_rows(actions, act_.get() + t * n_ * act_dim_);
  store_rows(mu_action, mu_.get() + t * n_ * act_dim_);
  store_rows(mu_next_action, mu_next_.get() + t * n_ * act_dim_);
  for (int i = 0; i < n_; ++i) rew_[t * n_ + i] = static_cast<float>(rewards[i]);
  for (std::size_t e = 0; e < id_count; ++e) {
    ids_[t * n_ * k_ + e] = static_cast<std::int8_t>((*ids)[e]);
    next_ids_[t * n_ * k_ + e] = static_cast<std::int8_t>((*next_ids)[e]);
  }
  term_[t] = terminated ? 1 : 0;
  trunc_[t] = truncated ? 1 : 0;
  next_ = (next_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
}

void ReplayBuffer::sample_indices(Rng& rng, int batch, std::vector<std::int64_t>& out) const {
  if (size_ < 1) throw std::logic_error("ReplayBuffer::sample_indices on an empty buffer");
  out.resize(static_cast<std::size_t>(n_) * batch);
  for (auto& index : out) index = static_cast<std::int64_t>(rng.below(size_));
}

std::vector<ReplayBuffer::Field> ReplayBuffer::fields() {
  const auto s = static_cast<std::size_t>(size_);
  const std::size_t obs_row = sizeof(float) * n_ * obs_dim_;
  const std::size_t act_row = sizeof(float) * n_ * act_dim_;
  // the end queue oldest first from slot 0, so that its entries are one block
  if (end_base_ != end_begin_) relayout_end_rows(end_slots_);
  std::vector<Field> out = {{"buffer.obs", obs_.get(), s * obs_row},
          {"buffer.end_obs", end_obs_.data(), static_cast<std::size_t>(end_rows()) * obs_row},
          {"buffer.next_row", next_row_.get(), s * sizeof(std::int64_t)},
          {"buffer.pending_obs", pending_.data(), obs_row},
          {"buffer.actions", act_.get(), s * act_row},
          {"buffer.mu_action", mu_.get(), s * act_row},
          {"buffer.mu_next_action", mu_next_.get(), s * act_row},
          {"buffer.rewards", rew_.get(), s * sizeof(float) * n_},
          {"buffer.terminated", term_.get(), s},
          {"buffer.truncated", trunc_.get(), s}};
  if (k_ > 0) {
    const std::size_t id_row = static_cast<std::size_t>(n_) * k_;
    out.push_back({"buffer.neighbour_ids", ids_.get(), s * id_row});
    out.push_back({"buffer.next_neighbour_ids", next_ids_.get(), s * id_row});
  }
  return out;
}

std::vector<std::int64_t> ReplayBuffer::layout() const {
  return {size_, next_, end_begin_, end_end_, pending_slot_};
}

void ReplayBuffer::restore_layout(const std::vector<std::int64_t>& layout) {
  const auto bad = [&] {
    std::string values;
    for (auto v : layout) values += (values.empty() ? "" : ", ") + std::to_string(v);
    return std::invalid_argument("replay buffer layout [" + values + "] does not fit capacity " +
                                 std::to_string(capacity_));
  };
  if (layout.size() != 5) throw bad();
  const std::int64_t size = layout[0], next = layout[1], end_begin = layout[2],
                     end_end = layout[3], pending = layout[4];
  // at most one end entry per stored row
  const bool ok = size >= 0 && size <= capacity_ && next >= 0 && next < capacity_ &&
                  (size == capacity_ || next == size) && end_begin >= 0 && end_end >= end_begin &&
                  end_end - end_begin <= size &&
                  (pending == -1 || (size > 0 && pending == (next + capacity_ - 1) % capacity_));
  if (!ok) throw bad();
  size_ = size;
  next_ = next;
  pending_slot_ = pending;
  // an empty queue laid out for the entries fields() will then receive, oldest in slot 0
  end_begin_ = end_base_ = end_end_ = end_begin;
  std::int64_t slots = kMinEndSlots;
  while (slots < end_end - end_begin) slots *= 2;
  relayout_end_rows(slots);
  end_end_ = end_end;
}

std::size_t ReplayBuffer::bytes_at_capacity() const {
  const auto c = static_cast<std::size_t>(capacity_);
  return c * sizeof(float) * (n_ * obs_dim_ + 3 * n_ * act_dim_ + n_) + c * sizeof(std::int64_t) +
         2 * c + 2 * c * static_cast<std::size_t>(n_ * k_);
}

}  // namespace spa
