#include "learn/replay_buffer.hpp"

#include <stdexcept>
#include <string>

namespace spa {

namespace {

// writes one [n, dim] double array as floats; the shape is checked by the caller's contract
void store_rows(const AgentArray& src, int rows, int cols, float* dst, const char* what) {
  if (src.rows() != rows || src.cols() != cols)
    throw std::invalid_argument(std::string("ReplayBuffer::add: ") + what + " has shape [" +
                                std::to_string(src.rows()) + ", " + std::to_string(src.cols()) +
                                "], expected [" + std::to_string(rows) + ", " +
                                std::to_string(cols) + "]");
  const double* s = src.data();
  for (int k = 0; k < rows * cols; ++k) dst[k] = static_cast<float>(s[k]);
}

}  // namespace

ReplayBuffer::ReplayBuffer(std::int64_t capacity, int num_agents, int obs_dim, int act_dim)
    : capacity_(capacity), n_(num_agents), obs_dim_(obs_dim), act_dim_(act_dim) {
  if (capacity < 1 || num_agents < 1 || obs_dim < 1 || act_dim < 1)
    throw std::invalid_argument("ReplayBuffer: capacity " + std::to_string(capacity) +
                                ", agents " + std::to_string(num_agents) + ", obs_dim " +
                                std::to_string(obs_dim) + ", act_dim " + std::to_string(act_dim) +
                                ": expected all >= 1");
  // new T[] without () leaves the pages untouched until written
  obs_.reset(new float[capacity * n_ * obs_dim_]);
  next_obs_.reset(new float[capacity * n_ * obs_dim_]);
  act_.reset(new float[capacity * n_ * act_dim_]);
  mu_.reset(new float[capacity * n_ * act_dim_]);
  mu_next_.reset(new float[capacity * n_ * act_dim_]);
  rew_.reset(new float[capacity * n_]);
  term_.reset(new std::uint8_t[capacity]);
  trunc_.reset(new std::uint8_t[capacity]);
}

void ReplayBuffer::add(const AgentArray& obs, const AgentArray& actions,
                       const Eigen::ArrayXd& rewards, const AgentArray& next_obs,
                       const AgentArray& mu_action, const AgentArray& mu_next_action,
                       bool terminated, bool truncated) {
  const std::int64_t t = next_;
  store_rows(obs, n_, obs_dim_, obs_.get() + t * n_ * obs_dim_, "obs");
  store_rows(next_obs, n_, obs_dim_, next_obs_.get() + t * n_ * obs_dim_, "next_obs");
  store_rows(actions, n_, act_dim_, act_.get() + t * n_ * act_dim_, "actions");
  store_rows(mu_action, n_, act_dim_, mu_.get() + t * n_ * act_dim_, "mu_action");
  store_rows(mu_next_action, n_, act_dim_, mu_next_.get() + t * n_ * act_dim_, "mu_next_action");
  if (rewards.size() != n_)
    throw std::invalid_argument("ReplayBuffer::add: rewards has " +
                                std::to_string(rewards.size()) + " entries, expected " +
                                std::to_string(n_));
  for (int i = 0; i < n_; ++i) rew_[t * n_ + i] = static_cast<float>(rewards[i]);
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
  return {{"buffer.obs", obs_.get(), s * obs_row},
          {"buffer.next_obs", next_obs_.get(), s * obs_row},
          {"buffer.actions", act_.get(), s * act_row},
          {"buffer.mu_action", mu_.get(), s * act_row},
          {"buffer.mu_next_action", mu_next_.get(), s * act_row},
          {"buffer.rewards", rew_.get(), s * sizeof(float) * n_},
          {"buffer.terminated", term_.get(), s},
          {"buffer.truncated", trunc_.get(), s}};
}

void ReplayBuffer::restore_layout(std::int64_t size, std::int64_t next) {
  const bool ok = size >= 0 && size <= capacity_ && next >= 0 && next < capacity_ &&
                  (size == capacity_ || next == size);
  if (!ok)
    throw std::invalid_argument("replay buffer layout size " + std::to_string(size) + ", next " +
                                std::to_string(next) + " does not fit capacity " +
                                std::to_string(capacity_));
  size_ = size;
  next_ = next;
}

std::size_t ReplayBuffer::bytes_at_capacity() const {
  const auto c = static_cast<std::size_t>(capacity_);
  return c * sizeof(float) * (2 * n_ * obs_dim_ + 3 * n_ * act_dim_ + n_) + 2 * c;
}

}  // namespace spa
