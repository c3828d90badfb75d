#pragma once
// B flocking environments stepped together from one action array, for learners that batch
// (the Python FlockingVecEnv is a thin view of this class). Environments that end are reset at
// once with the next seed of one shared counter, handed out in environment order, so a run is a
// function of the first seed alone whatever the thread count.

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "flocking/flocking_env.hpp"

namespace spa {

/// Runs fn(begin, end) over [0, count) split into one contiguous chunk per thread; the calling
/// thread takes the first chunk. Workers live as long as the pool. An exception in any chunk is
/// rethrown by run() after every chunk has finished.
class ChunkPool {
 public:
  /// threads >= 1; 1 runs everything on the caller.
  explicit ChunkPool(int threads);
  ~ChunkPool();
  ChunkPool(const ChunkPool&) = delete;
  ChunkPool& operator=(const ChunkPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  void run(int count, const std::function<void(int, int)>& fn);

 private:
  void work(int index);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int, int)>* fn_ = nullptr;
  int count_ = 0;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::vector<std::exception_ptr> errors_;
};

/// Where step() and reset() write, each a C-contiguous array the caller owns; T is float or
/// double. Null pointers are skipped (except obs).
template <class T>
struct VecOutputs {
  T* obs = nullptr;             ///< [B, n, obs_dim]: after a step that ended an episode, the new episode's
  T* rewards = nullptr;         ///< [B, n]
  T* reward_terms = nullptr;    ///< [B, n, kNumRewardTerms], unweighted
  T* force = nullptr;           ///< [B, n], applied force, units/step^2
  T* flock_distance = nullptr;  ///< [B, n], d_f after the move, units
  T* final_obs = nullptr;       ///< [B, n, obs_dim]: the last observation of an episode that ended, else 0
  bool* terminated = nullptr;   ///< [B]
  bool* truncated = nullptr;    ///< [B]
  std::int8_t* outcome = nullptr;    ///< [B], spa::Outcome of the step (before any auto-reset)
  std::int32_t* length = nullptr;    ///< [B], steps of the episode the step belonged to
  std::uint64_t* seed = nullptr;     ///< [B], seed of the episode the step belonged to
};

class FlockingVecEnv {
 public:
  /// Validates the config (std::invalid_argument); num_envs >= 1; threads >= 1.
  FlockingVecEnv(const FlockingConfig& config, int num_envs, int threads = 1);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int num_agents() const { return envs_.front().num_agents(); }
  int obs_dim() const { return envs_.front().observation_spec().dim(); }
  int act_dim() const { return envs_.front().action_spec().dim(); }
  int threads() const { return pool_.threads(); }
  const FlockingEnv& env(int i) const { return envs_[static_cast<std::size_t>(i)]; }
  /// The seed the next auto-reset takes.
  std::uint64_t next_seed() const { return next_seed_; }

  /// Resets environment i with seed + i; auto-resets then continue from seed + B.
  template <class T>
  void reset(std::uint64_t seed, const VecOutputs<T>& out);

  /// actions [B, n, act_dim], C-contiguous. Every action is checked to be finite before any
  /// environment moves (std::invalid_argument naming the environment, agent and component, and
  /// nothing changes); out-of-box actions are clipped as FlockingEnv::step does.
  template <class T>
  void step(const double* actions, const VecOutputs<T>& out);

 private:
  template <class T>
  void write_obs(int i, T* obs) const;

  std::vector<FlockingEnv> envs_;
  std::vector<AgentArray> actions_;  // [B] of [n, act_dim]
  std::vector<std::uint64_t> reset_seeds_;  // [B]: seed of env i's next episode, 0 unless it ended
  std::vector<char> ended_;
  std::uint64_t next_seed_ = 0;
  bool has_reset_ = false;
  ChunkPool pool_;
};

extern template void FlockingVecEnv::reset<float>(std::uint64_t, const VecOutputs<float>&);
extern template void FlockingVecEnv::reset<double>(std::uint64_t, const VecOutputs<double>&);
extern template void FlockingVecEnv::step<float>(const double*, const VecOutputs<float>&);
extern template void FlockingVecEnv::step<double>(const double*, const VecOutputs<double>&);

}  // namespace spa
