#include "flocking/flocking_vec_env.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace spa {

// --- ChunkPool ------------------------------------------------------------------------------

ChunkPool::ChunkPool(int threads) {
  if (threads < 1)
    throw std::invalid_argument("invalid threads = " + std::to_string(threads) + ": expected >= 1");
  errors_.resize(static_cast<std::size_t>(threads));
  for (int k = 1; k < threads; ++k) workers_.emplace_back([this, k] { work(k); });
}

ChunkPool::~ChunkPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (auto& w : workers_) w.join();
}

namespace {
void chunk_bounds(int count, int parts, int index, int& begin, int& end) {
  begin = static_cast<int>(static_cast<std::int64_t>(count) * index / parts);
  end = static_cast<int>(static_cast<std::int64_t>(count) * (index + 1) / parts);
}
}  // namespace

void ChunkPool::work(int index) {
  std::uint64_t seen = 0;
  for (;;) {
    const std::function<void(int, int)>* fn;
    int count;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      fn = fn_;
      count = count_;
    }
    int begin, end;
    chunk_bounds(count, threads(), index, begin, end);
    try {
      if (begin < end) (*fn)(begin, end);
    } catch (...) {
      errors_[static_cast<std::size_t>(index)] = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_.notify_one();
    }
  }
}

void ChunkPool::run(int count, const std::function<void(int, int)>& fn) {
  if (workers_.empty()) {
    if (count > 0) fn(0, count);
    return;
  }
  for (auto& e : errors_) e = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fn_ = &fn;
    count_ = count;
    pending_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  start_.notify_all();
  int begin, end;
  chunk_bounds(count, threads(), 0, begin, end);
  try {
    if (begin < end) fn(begin, end);
  } catch (...) {
    errors_[0] = std::current_exception();
  }
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return pending_ == 0; });
  }
  for (auto& e : errors_)
    if (e) std::rethrow_exception(e);
}

// --- FlockingVecEnv -------------------------------------------------------------------------

FlockingVecEnv::FlockingVecEnv(const FlockingConfig& config, int num_envs, int threads)
    : pool_(threads) {
  if (num_envs < 1)
    throw std::invalid_argument("invalid num_envs = " + std::to_string(num_envs) + ": expected >= 1");
  envs_.reserve(static_cast<std::size_t>(num_envs));
  envs_.emplace_back(config);  // validates once; the copies share the checked config
  for (int i = 1; i < num_envs; ++i) envs_.push_back(envs_.front());
  actions_.assign(static_cast<std::size_t>(num_envs), AgentArray::Zero(num_agents(), act_dim()));
  reset_seeds_.assign(static_cast<std::size_t>(num_envs), 0);
  ended_.assign(static_cast<std::size_t>(num_envs), 0);
}

template <class T>
void FlockingVecEnv::write_obs(int i, T* obs) const {
  const AgentArray& o = envs_[static_cast<std::size_t>(i)].last_result().observations;
  T* dst = obs + static_cast<std::size_t>(i) * static_cast<std::size_t>(o.size());
  for (Eigen::Index k = 0; k < o.size(); ++k) dst[k] = static_cast<T>(o.data()[k]);
}

template <class T>
void FlockingVecEnv::reset(std::uint64_t seed, const VecOutputs<T>& out) {
  pool_.run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      envs_[static_cast<std::size_t>(i)].reset(seed + static_cast<std::uint64_t>(i));
      write_obs(i, out.obs);
    }
  });
  next_seed_ = seed + static_cast<std::uint64_t>(num_envs());
  has_reset_ = true;
}

template <class T>
void FlockingVecEnv::step(const double* actions, const VecOutputs<T>& out) {
  const int n = num_agents(), a_dim = act_dim(), d = obs_dim();
  const std::size_t per_env = static_cast<std::size_t>(n) * static_cast<std::size_t>(a_dim);
  for (std::size_t k = 0; k < per_env * envs_.size(); ++k)
    if (!std::isfinite(actions[k])) {
      const std::size_t env = k / per_env, agent = (k % per_env) / a_dim, comp = k % a_dim;
      throw std::invalid_argument("invalid actions[" + std::to_string(env) + ", " +
                                  std::to_string(agent) + ", " + std::to_string(comp) +
                                  "] = " + std::to_string(actions[k]) + ": expected a finite number");
    }
  if (!has_reset_) throw std::logic_error("FlockingVecEnv::step before reset()");

  pool_.run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      AgentArray& act = actions_[ui];
      std::copy(actions + ui * per_env, actions + (ui + 1) * per_env, act.data());
      const std::uint64_t episode_seed = envs_[ui].state().seed;
      const StepResult& r = envs_[ui].step(act);
      const std::size_t row = ui * static_cast<std::size_t>(n);
      for (int a = 0; a < n; ++a) {
        if (out.rewards) out.rewards[row + a] = static_cast<T>(r.rewards[a]);
        if (out.force) out.force[row + a] = static_cast<T>(r.info(a, kInfoForce));
        if (out.flock_distance) out.flock_distance[row + a] = static_cast<T>(r.info(a, kInfoFlockDistance));
        if (out.reward_terms)
          for (int k = 0; k < kNumRewardTerms; ++k)
            out.reward_terms[(row + a) * kNumRewardTerms + k] = static_cast<T>(r.reward_terms(a, k));
      }
      if (out.terminated) out.terminated[i] = r.terminated;
      if (out.truncated) out.truncated[i] = r.truncated;
      if (out.outcome) out.outcome[i] = static_cast<std::int8_t>(r.outcome);
      if (out.length) out.length[i] = r.t;
      if (out.seed) out.seed[i] = episode_seed;
      ended_[ui] = r.terminated || r.truncated;
      if (out.final_obs) {
        T* dst = out.final_obs + ui * static_cast<std::size_t>(n) * d;
        if (ended_[ui]) write_obs(i, out.final_obs);
        else std::fill(dst, dst + static_cast<std::size_t>(n) * d, T(0));
      }
      if (!ended_[ui]) write_obs(i, out.obs);
    }
  });

  // seeds in environment order, so that the thread split cannot change who gets which
  bool any = false;
  for (std::size_t i = 0; i < envs_.size(); ++i)
    if (ended_[i]) {
      reset_seeds_[i] = next_seed_++;
      any = true;
    }
  if (!any) return;
  pool_.run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      if (!ended_[ui]) continue;
      envs_[ui].reset(reset_seeds_[ui]);
      write_obs(i, out.obs);
    }
  });
}

template void FlockingVecEnv::reset<float>(std::uint64_t, const VecOutputs<float>&);
template void FlockingVecEnv::reset<double>(std::uint64_t, const VecOutputs<double>&);
template void FlockingVecEnv::step<float>(const double*, const VecOutputs<float>&);
template void FlockingVecEnv::step<double>(const double*, const VecOutputs<double>&);

}  // namespace spa
