#pragma once
// B copies of one MultiAgentEnv stepped together from one action array, on a pool of threads, with
// Gymnasium 1.x's three autoreset modes (the Python vector envs are thin views of this class).
// Episodes that start by themselves take the next seed of one shared counter, handed out in
// environment order, so a run is a function of the first seed alone whatever the thread count.

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "spa/core/multi_agent_env.hpp"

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

/// When an environment whose episode has ended starts the next one (gymnasium.vector.AutoresetMode).
enum class AutoresetMode : std::uint8_t {
  /// within the step that ended it: that step returns the new episode's observation, and the
  /// ended episode's last one goes to final_obs
  kSameStep,
  /// at the next step, which returns the new episode's observation with reward 0, terminated and
  /// truncated false, and ignores that environment's action
  kNextStep,
  /// never by itself: reset(mask, ...) starts it, and stepping it before throws
  kDisabled,
};

/// "same_step", "next_step", "disabled".
const char* autoreset_mode_name(AutoresetMode mode);
/// The mode called `name`; std::invalid_argument naming the three otherwise.
AutoresetMode autoreset_mode_from_name(const std::string& name);

/// Where VecEnv writes, each a C-contiguous array the caller owns; T is float or double. Null
/// pointers are skipped (except obs).
template <class T>
struct VecEnvOutputs {
  T* obs = nullptr;           ///< [B, n, obs_dim]: every env's current observation
  T* rewards = nullptr;       ///< [B, n]
  T* reward_terms = nullptr;  ///< [B, n, spec's reward_terms], unweighted
  /// one [B, n] array per info column of the env's spec, in its order (a null entry, or a
  /// shorter vector, skips columns)
  std::vector<T*> info;
  /// [B, n, obs_dim], same_step only: the last observation of an episode that ended in this
  /// step, else 0 (the other modes return that observation in obs and leave final_obs alone)
  T* final_obs = nullptr;
  bool* terminated = nullptr;      ///< [B]
  bool* truncated = nullptr;       ///< [B]
  std::int8_t* outcome = nullptr;  ///< [B], the env's outcome code of the step (before a same-step reset)
  std::int32_t* length = nullptr;  ///< [B], steps of the episode the step belonged to
  std::uint64_t* seed = nullptr;   ///< [B], seed of the episode the step belonged to
  /// [B, n, k] beside obs: who fills each of the k records of the observation's set of
  /// neighbours (MultiAgentEnv::observed_neighbours; -1 for padding). Only for an env whose
  /// observation has such a set (k = its members).
  std::int32_t* neighbour_ids = nullptr;
  /// [B, n, k] beside final_obs (same_step only): the ids of the last observation of an episode
  /// that ended in this step, else -1
  std::int32_t* final_neighbour_ids = nullptr;
};

class VecEnv {
 public:
  /// num_envs copies (clone()) of `prototype`, which is left as it is; num_envs >= 1,
  /// threads >= 1 (std::invalid_argument naming the value).
  VecEnv(const MultiAgentEnv& prototype, int num_envs, int threads = 1,
         AutoresetMode mode = AutoresetMode::kSameStep);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int num_agents() const { return envs_.front()->num_agents(); }
  int obs_dim() const { return envs_.front()->observation_spec().dim(); }
  int act_dim() const { return envs_.front()->action_spec().dim(); }
  int threads() const { return pool_.threads(); }
  AutoresetMode autoreset_mode() const { return mode_; }
  const MultiAgentEnv& env(int i) const { return *envs_[static_cast<std::size_t>(i)]; }
  MultiAgentEnv& env(int i) { return *envs_[static_cast<std::size_t>(i)]; }
  /// The seed the next episode that starts without one takes.
  std::uint64_t next_seed() const { return next_seed_; }
  bool has_reset() const { return has_reset_; }
  /// Whether env i's episode has ended and it has not started another yet (next_step: until the
  /// next step; disabled: until reset(mask) resets it; same_step: never).
  bool ended(int i) const { return waiting_[static_cast<std::size_t>(i)] != 0; }

  /// Resets environment i with seed + i; episodes that start later continue from seed + B.
  /// out.seed, if given, receives each env's seed.
  template <class T>
  void reset(std::uint64_t seed, const VecEnvOutputs<T>& out);

  /// Resets the environments where mask[i] (mask: [B]) and leaves the others in their episodes;
  /// out.obs receives every env's current observation, out.seed (if given) every env's episode
  /// seed. With a seed, env i takes seed + i and later episodes continue from seed + B; without,
  /// the reset envs take the counter's next seeds in environment order. Throws std::logic_error
  /// before a first reset() and std::invalid_argument for a mask that selects no env.
  template <class T>
  void reset(const bool* mask, std::optional<std::uint64_t> seed, const VecEnvOutputs<T>& out);

  /// Puts environment i in the middle of an episode again: reset(seed), then its steps with
  /// `actions` ([steps, n, act_dim] laid end to end), none of which may end the episode
  /// (std::logic_error otherwise); every environment must be replayed (or reset) this way
  /// before the first step. How an on-policy trainer resumes its rollout envs without an
  /// env-specific snapshot.
  void replay(int i, std::uint64_t seed, const std::vector<double>& actions);
  /// After replay() of every env: the seed the next episode that starts without one takes.
  void set_next_seed(std::uint64_t seed);
  /// The seed of env i's current episode.
  std::uint64_t episode_seed(int i) const { return episode_seed_[static_cast<std::size_t>(i)]; }
  /// Writes every env's current observation (and out.neighbour_ids) without stepping.
  template <class T>
  void observe(const VecEnvOutputs<T>& out) const;
  /// k, the records of the observation's set of neighbours (0: none).
  int neighbour_records() const { return records_; }

  /// actions [B, n, act_dim], C-contiguous. Every action is checked to be finite before any
  /// environment moves (std::invalid_argument naming the environment, agent and component, and
  /// nothing changes); so is, under disabled, that no env that ended is stepped
  /// (std::logic_error naming them). Out-of-box actions are clipped as the env's step() does.
  template <class T>
  void step(const double* actions, const VecEnvOutputs<T>& out);

 private:
  template <class T>
  void write_obs(int i, T* obs) const;
  template <class T>
  void write_start(int i, const VecEnvOutputs<T>& out) const;
  void write_ids(int i, std::int32_t* ids) const;
  void start_episode(int i, std::uint64_t seed);

  std::vector<std::unique_ptr<MultiAgentEnv>> envs_;
  std::vector<const AgentArray*> obs_;      // [B]: each env's latest observations (its own buffer)
  std::vector<AgentArray> actions_;         // [B] of [n, act_dim]
  std::vector<std::uint64_t> episode_seed_; // [B]: seed of each env's current episode
  std::vector<std::uint64_t> start_seed_;   // [B]: seed of the episode env i starts in this call
  std::vector<char> starts_;                // [B]: env i starts an episode in this call
  std::vector<char> waiting_;               // [B]: see ended()
  AutoresetMode mode_;
  std::uint64_t next_seed_ = 0;
  bool has_reset_ = false;
  int records_ = 0;
  ChunkPool pool_;
};

extern template void VecEnv::reset<float>(std::uint64_t, const VecEnvOutputs<float>&);
extern template void VecEnv::reset<double>(std::uint64_t, const VecEnvOutputs<double>&);
extern template void VecEnv::reset<float>(const bool*, std::optional<std::uint64_t>, const VecEnvOutputs<float>&);
extern template void VecEnv::reset<double>(const bool*, std::optional<std::uint64_t>, const VecEnvOutputs<double>&);
extern template void VecEnv::step<float>(const double*, const VecEnvOutputs<float>&);
extern template void VecEnv::step<double>(const double*, const VecEnvOutputs<double>&);
extern template void VecEnv::observe<float>(const VecEnvOutputs<float>&) const;
extern template void VecEnv::observe<double>(const VecEnvOutputs<double>&) const;

}  // namespace spa
