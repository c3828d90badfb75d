#pragma once
// B flocking environments stepped together from one action array, for learners that batch: the
// generic VecEnv (core/vec_env.hpp) over FlockingEnv copies, with the flocking info columns as
// named outputs. Environments that end are reset (by default at once) with the next seed of one
// shared counter, handed out in environment order, so a run is a function of the first seed alone
// whatever the thread count.

#include <cstdint>
#include <vector>

#include "core/vec_env.hpp"
#include "flocking/flocking_env.hpp"

namespace spa {

/// Where step() and reset() write: VecEnv's outputs, with the two info columns of the flocking
/// spec by name (VecEnvOutputs::info is left empty and filled from them). Null pointers are
/// skipped (except obs).
template <class T>
struct VecOutputs : VecEnvOutputs<T> {
  T* force = nullptr;           ///< [B, n], applied force, units/step^2
  T* flock_distance = nullptr;  ///< [B, n], d_f after the move, units
};

class FlockingVecEnv {
 public:
  /// Validates the config (std::invalid_argument); num_envs >= 1; threads >= 1. `mode`: when an
  /// env that ended starts again (VecEnv's AutoresetMode; same_step: within the step).
  FlockingVecEnv(const FlockingConfig& config, int num_envs, int threads = 1,
                 AutoresetMode mode = AutoresetMode::kSameStep);

  int num_envs() const { return vec_.num_envs(); }
  int num_agents() const { return vec_.num_agents(); }
  int obs_dim() const { return vec_.obs_dim(); }
  int act_dim() const { return vec_.act_dim(); }
  int threads() const { return vec_.threads(); }
  AutoresetMode autoreset_mode() const { return vec_.autoreset_mode(); }
  /// every env is a clone() of a FlockingEnv, itself a FlockingEnv
  const FlockingEnv& env(int i) const { return static_cast<const FlockingEnv&>(vec_.env(i)); }
  /// The seed the next auto-reset takes.
  std::uint64_t next_seed() const { return vec_.next_seed(); }

  /// Resets environment i with seed + i; auto-resets then continue from seed + B.
  template <class T>
  void reset(std::uint64_t seed, const VecOutputs<T>& out);

  /// actions [B, n, act_dim], C-contiguous, as VecEnv::step: every action is checked to be finite
  /// before any environment moves (std::invalid_argument naming the environment, agent and
  /// component, and nothing changes); out-of-box actions are clipped as FlockingEnv::step does.
  template <class T>
  void step(const double* actions, const VecOutputs<T>& out);

 private:
  VecEnv vec_;
};

extern template void FlockingVecEnv::reset<float>(std::uint64_t, const VecOutputs<float>&);
extern template void FlockingVecEnv::reset<double>(std::uint64_t, const VecOutputs<double>&);
extern template void FlockingVecEnv::step<float>(const double*, const VecOutputs<float>&);
extern template void FlockingVecEnv::step<double>(const double*, const VecOutputs<double>&);

}  // namespace spa
