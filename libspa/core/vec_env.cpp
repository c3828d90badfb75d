#include "spa/core/vec_env.hpp"

#include <algorithm>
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

// --- autoreset modes ------------------------------------------------------------------------

const char* autoreset_mode_name(AutoresetMode mode) {
  switch (mode) {
    case AutoresetMode::kSameStep: return "same_step";
    case AutoresetMode::kNextStep: return "next_step";
    case AutoresetMode::kDisabled: return "disabled";
  }
  return "unknown";
}

AutoresetMode autoreset_mode_from_name(const std::string& name) {
  for (const auto mode : {AutoresetMode::kSameStep, AutoresetMode::kNextStep, AutoresetMode::kDisabled})
    if (name == autoreset_mode_name(mode)) return mode;
  throw std::invalid_argument("invalid autoreset_mode = '" + name +
                              "': expected same_step, next_step or disabled");
}

// --- VecEnv ---------------------------------------------------------------------------------

VecEnv::VecEnv(const MultiAgentEnv& prototype, int num_envs, int threads, AutoresetMode mode)
    : mode_(mode), pool_(threads) {
  if (num_envs < 1)
    throw std::invalid_argument("invalid num_envs = " + std::to_string(num_envs) + ": expected >= 1");
  const auto b = static_cast<std::size_t>(num_envs);
  envs_.reserve(b);
  for (std::size_t i = 0; i < b; ++i) envs_.push_back(prototype.clone());
  obs_.assign(b, nullptr);
  actions_.assign(b, AgentArray::Zero(num_agents(), act_dim()));
  episode_seed_.assign(b, 0);
  start_seed_.assign(b, 0);
  starts_.assign(b, 0);
  waiting_.assign(b, 0);
  records_ = prototype.observation_spec().set_slice().members;
}

void VecEnv::write_ids(int i, std::int32_t* ids) const {
  if (!ids || records_ == 0) return;
  thread_local std::vector<int> observed;
  envs_[static_cast<std::size_t>(i)]->observed_neighbours(observed);
  const std::size_t per_env = static_cast<std::size_t>(num_agents()) * static_cast<std::size_t>(records_);
  std::int32_t* dst = ids + static_cast<std::size_t>(i) * per_env;
  if (observed.size() != per_env)
    throw std::logic_error("VecEnv: env " + std::to_string(i) + " reports " + std::to_string(observed.size()) +
                           " neighbour ids, its observation has " + std::to_string(per_env));
  std::copy(observed.begin(), observed.end(), dst);
}

void VecEnv::replay(int i, std::uint64_t seed, const std::vector<double>& actions) {
  const auto ui = static_cast<std::size_t>(i);
  const std::size_t per_step = static_cast<std::size_t>(num_agents()) * static_cast<std::size_t>(act_dim());
  if (ui >= envs_.size() || actions.size() % per_step != 0)
    throw std::invalid_argument("VecEnv::replay: env " + std::to_string(i) + " of " + std::to_string(num_envs()) +
                                ", " + std::to_string(actions.size()) + " action values (expected a multiple of " +
                                std::to_string(per_step) + ")");
  start_episode(i, seed);
  AgentArray& act = actions_[ui];
  for (std::size_t at = 0; at < actions.size(); at += per_step) {
    std::copy_n(actions.begin() + static_cast<std::ptrdiff_t>(at), per_step, act.data());
    const StepResult& r = envs_[ui]->step(act);
    obs_[ui] = &r.observations;
    if (r.terminated || r.truncated)
      throw std::logic_error("VecEnv::replay: env " + std::to_string(i) + "'s episode of seed " + std::to_string(seed) +
                             " ends at step " + std::to_string(r.t) + " of the replay");
  }
}

void VecEnv::set_next_seed(std::uint64_t seed) {
  next_seed_ = seed;
  has_reset_ = true;
}

template <class T>
void VecEnv::observe(const VecEnvOutputs<T>& out) const {
  for (int i = 0; i < num_envs(); ++i) {
    if (!obs_[static_cast<std::size_t>(i)]) throw std::logic_error("VecEnv::observe before every env was reset");
    write_obs(i, out.obs);
    write_ids(i, out.neighbour_ids);
  }
}

template <class T>
void VecEnv::write_obs(int i, T* obs) const {
  const AgentArray& o = *obs_[static_cast<std::size_t>(i)];
  T* dst = obs + static_cast<std::size_t>(i) * static_cast<std::size_t>(o.size());
  for (Eigen::Index k = 0; k < o.size(); ++k) dst[k] = static_cast<T>(o.data()[k]);
}

void VecEnv::start_episode(int i, std::uint64_t seed) {
  const auto ui = static_cast<std::size_t>(i);
  obs_[ui] = &envs_[ui]->reset(seed);
  episode_seed_[ui] = seed;
  waiting_[ui] = 0;
}

template <class T>
void VecEnv::reset(std::uint64_t seed, const VecEnvOutputs<T>& out) {
  pool_.run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      start_episode(i, seed + static_cast<std::uint64_t>(i));
      write_obs(i, out.obs);
      write_ids(i, out.neighbour_ids);
      if (out.seed) out.seed[i] = episode_seed_[static_cast<std::size_t>(i)];
    }
  });
  next_seed_ = seed + static_cast<std::uint64_t>(num_envs());
  has_reset_ = true;
}

template <class T>
void VecEnv::reset(const bool* mask, std::optional<std::uint64_t> seed, const VecEnvOutputs<T>& out) {
  if (!has_reset_)
    throw std::logic_error("VecEnv::reset with a mask before a first reset(): reset every env first");
  bool any = false;
  for (int i = 0; i < num_envs(); ++i) any = any || mask[i];
  if (!any) throw std::invalid_argument("invalid reset mask: it selects no env (expected at least one)");
  // seeds in environment order, so that the thread split cannot change who gets which
  for (std::size_t i = 0; i < envs_.size(); ++i)
    if (mask[i]) start_seed_[i] = seed ? *seed + i : next_seed_++;
  if (seed) next_seed_ = *seed + static_cast<std::uint64_t>(num_envs());
  pool_.run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      if (mask[i]) start_episode(i, start_seed_[static_cast<std::size_t>(i)]);
      write_obs(i, out.obs);
      write_ids(i, out.neighbour_ids);
      if (out.seed) out.seed[i] = episode_seed_[static_cast<std::size_t>(i)];
    }
  });
}

template <class T>
void VecEnv::write_start(int i, const VecEnvOutputs<T>& out) const {
  // the step that starts an episode under next_step: the new episode's t = 0, nothing earned
  const auto ui = static_cast<std::size_t>(i);
  const std::size_t n = static_cast<std::size_t>(num_agents()), row = ui * n;
  const std::size_t n_terms = envs_[ui]->episode_spec().reward_terms.size();
  for (std::size_t a = 0; a < n; ++a) {
    if (out.rewards) out.rewards[row + a] = T(0);
    for (T* column : out.info)
      if (column) column[row + a] = T(0);
    if (out.reward_terms)
      for (std::size_t k = 0; k < n_terms; ++k) out.reward_terms[(row + a) * n_terms + k] = T(0);
  }
  if (out.terminated) out.terminated[i] = false;
  if (out.truncated) out.truncated[i] = false;
  if (out.outcome) out.outcome[i] = 0;
  if (out.length) out.length[i] = 0;
  if (out.seed) out.seed[i] = episode_seed_[ui];
}

template <class T>
void VecEnv::step(const double* actions, const VecEnvOutputs<T>& out) {
  const int n = num_agents(), a_dim = act_dim(), d = obs_dim();
  const std::size_t per_env = static_cast<std::size_t>(n) * static_cast<std::size_t>(a_dim);
  for (std::size_t k = 0; k < per_env * envs_.size(); ++k)
    if (!std::isfinite(actions[k])) {
      const std::size_t env = k / per_env, agent = (k % per_env) / a_dim, comp = k % a_dim;
      throw std::invalid_argument("invalid actions[" + std::to_string(env) + ", " +
                                  std::to_string(agent) + ", " + std::to_string(comp) +
                                  "] = " + std::to_string(actions[k]) + ": expected a finite number");
    }
  if (!has_reset_) throw std::logic_error("VecEnv::step before reset()");
  if (mode_ == AutoresetMode::kDisabled) {
    std::string ended;
    for (std::size_t i = 0; i < envs_.size(); ++i)
      if (waiting_[i]) ended += (ended.empty() ? "" : ", ") + std::to_string(i);
    if (!ended.empty())
      throw std::logic_error("step() of ended episodes (envs " + ended +
                             ") under autoreset_mode disabled: reset them with a mask first");
  }
  // under next_step the envs that ended last step start now, with seeds in environment order
  if (mode_ == AutoresetMode::kNextStep)
    for (std::size_t i = 0; i < envs_.size(); ++i) {
      starts_[i] = waiting_[i];
      if (starts_[i]) start_seed_[i] = next_seed_++;
    }

  const std::size_t n_info = envs_.front()->episode_spec().info.size();
  pool_.run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      if (mode_ == AutoresetMode::kNextStep && starts_[ui]) {
        start_episode(i, start_seed_[ui]);  // the action is ignored
        write_start(i, out);
        write_obs(i, out.obs);
        write_ids(i, out.neighbour_ids);
        continue;
      }
      AgentArray& act = actions_[ui];
      std::copy(actions + ui * per_env, actions + (ui + 1) * per_env, act.data());
      const StepResult& r = envs_[ui]->step(act);
      obs_[ui] = &r.observations;
      const std::size_t row = ui * static_cast<std::size_t>(n);
      const auto n_terms = static_cast<std::size_t>(r.reward_terms.cols());
      for (int a = 0; a < n; ++a) {
        if (out.rewards) out.rewards[row + a] = static_cast<T>(r.rewards[a]);
        for (std::size_t c = 0; c < n_info && c < out.info.size(); ++c)
          if (out.info[c]) out.info[c][row + a] = static_cast<T>(r.info(a, static_cast<Eigen::Index>(c)));
        if (out.reward_terms)
          for (std::size_t k = 0; k < n_terms; ++k)
            out.reward_terms[(row + a) * n_terms + k] = static_cast<T>(r.reward_terms(a, static_cast<Eigen::Index>(k)));
      }
      if (out.terminated) out.terminated[i] = r.terminated;
      if (out.truncated) out.truncated[i] = r.truncated;
      if (out.outcome) out.outcome[i] = static_cast<std::int8_t>(r.outcome);
      if (out.length) out.length[i] = r.t;
      if (out.seed) out.seed[i] = episode_seed_[ui];
      const bool ended = r.terminated || r.truncated;
      if (mode_ != AutoresetMode::kSameStep) {
        waiting_[ui] = ended;
        write_obs(i, out.obs);
        write_ids(i, out.neighbour_ids);
        continue;
      }
      starts_[ui] = ended;
      if (out.final_obs) {
        T* dst = out.final_obs + ui * static_cast<std::size_t>(n) * d;
        if (ended) write_obs(i, out.final_obs);
        else std::fill(dst, dst + static_cast<std::size_t>(n) * d, T(0));
      }
      if (out.final_neighbour_ids && records_ > 0) {
        if (ended) {
          write_ids(i, out.final_neighbour_ids);
        } else {
          std::int32_t* dst = out.final_neighbour_ids + ui * static_cast<std::size_t>(n) * records_;
          std::fill(dst, dst + static_cast<std::size_t>(n) * records_, -1);
        }
      }
      if (!ended) {
        write_obs(i, out.obs);
        write_ids(i, out.neighbour_ids);
      }
    }
  });
  if (mode_ != AutoresetMode::kSameStep) return;

  // same step: the envs that ended start again now, seeds in environment order
  bool any = false;
  for (std::size_t i = 0; i < envs_.size(); ++i)
    if (starts_[i]) {
      start_seed_[i] = next_seed_++;
      any = true;
    }
  if (!any) return;
  pool_.run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      if (!starts_[static_cast<std::size_t>(i)]) continue;
      start_episode(i, start_seed_[static_cast<std::size_t>(i)]);
      write_obs(i, out.obs);
      write_ids(i, out.neighbour_ids);
    }
  });
}

template void VecEnv::reset<float>(std::uint64_t, const VecEnvOutputs<float>&);
template void VecEnv::reset<double>(std::uint64_t, const VecEnvOutputs<double>&);
template void VecEnv::reset<float>(const bool*, std::optional<std::uint64_t>, const VecEnvOutputs<float>&);
template void VecEnv::reset<double>(const bool*, std::optional<std::uint64_t>, const VecEnvOutputs<double>&);
template void VecEnv::step<float>(const double*, const VecEnvOutputs<float>&);
template void VecEnv::step<double>(const double*, const VecEnvOutputs<double>&);
template void VecEnv::observe<float>(const VecEnvOutputs<float>&) const;
template void VecEnv::observe<double>(const VecEnvOutputs<double>&) const;

}  // namespace spa
