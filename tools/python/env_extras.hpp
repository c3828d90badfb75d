#pragma once
// What the Python env classes show of an env beyond MultiAgentEnv, one implementation per env
// type: PettingZoo's global state() and its bounds, the rgb_array frame, and a snapshot of the
// episode in progress (what copies and pickles store). extras_for picks the env's.

#include <pybind11/pybind11.h>

#include <memory>
#include <vector>

#include "spa/core/multi_agent_env.hpp"
#include "spa/flocking/episode_raster.hpp"

namespace spa_python {

class EnvExtras {
 public:
  virtual ~EnvExtras() = default;

  /// state_space's bounds; the state has their length.
  const std::vector<double>& state_low() const { return state_low_; }
  const std::vector<double>& state_high() const { return state_high_; }
  int state_dim() const { return static_cast<int>(state_low_.size()); }
  /// The current episode's global state into out[0 .. state_dim()).
  virtual void write_state(const spa::MultiAgentEnv& env, double* out) const = 0;
  /// The current state as a frame (render_mode "rgb_array"); touches no Python object.
  virtual spa::RgbImage frame(const spa::MultiAgentEnv& env) const = 0;
  /// The episode in progress as plain values and float64 arrays.
  virtual pybind11::dict snapshot(const spa::MultiAgentEnv& env) const = 0;
  /// Continues a snapshot() in an env of the same config (ValueError / std::invalid_argument on
  /// shapes of another).
  virtual void restore(spa::MultiAgentEnv& env, const pybind11::dict& snapshot) const = 0;

 protected:
  std::vector<double> state_low_, state_high_;
};

/// The extras of env's type (FlockingEnv, MpeSpreadEnv), for envs of the same config as `env`;
/// std::invalid_argument for another type.
std::unique_ptr<EnvExtras> extras_for(const spa::MultiAgentEnv& env);

}  // namespace spa_python
