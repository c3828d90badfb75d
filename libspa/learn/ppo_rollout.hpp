#pragma once
// What a PPO rollout holds (T steps of B environments of n agents), plain data, and the two
// computations over it that need no network: GAE(gamma, lambda) with truncation bootstrapped
// from V of the episode's last observation, and MAPPO's running value normaliser. The learner
// (ppo_learner.hpp) fills the rollout while acting and reads it in its epochs. Torch-free.
//
// Layout: env-step major, the way VecEnv writes a step: element (t, b, i) of a per-agent array
// at (t B + b) n + i, and its vector of width W at ((t B + b) n + i) W.

#include <cstdint>
#include <vector>

namespace spa {

struct PpoRollout {
  std::int64_t steps = 0, envs = 0, agents = 0, obs_dim = 0, act_dim = 0;
  std::int64_t records = 0;  ///< k, neighbour records per observation (the set value); 0: none

  std::vector<float> obs;          ///< [T + 1, B, n, O]: o_t (slot T: the observation after the last step)
  std::vector<std::int32_t> ids;   ///< [T + 1, B, n, k]: who fills o_t's neighbour records (records > 0)
  std::vector<float> pre;          ///< [T, B, n, A]: x = mu + sigma eps, the sample before tanh
  std::vector<float> eps;          ///< [T, B, n, A]: eps ~ N(0, 1), the sample's draw
  std::vector<float> logp;         ///< [T, B, n]: log N(x; mu, sigma) under the acting policy
  std::vector<float> value_raw;    ///< [T, B, n]: V's output (normalised units under value_norm)
  std::vector<float> value;        ///< [T + 1, B, n]: V in return units (slot T: the bootstrap)
  std::vector<float> reward;       ///< [T, B, n]
  std::vector<std::uint8_t> terminated;  ///< [T, B]: the step ended its episode in a terminal state
  std::vector<std::uint8_t> truncated;   ///< [T, B]: the step ended its episode by the time limit
  /// [T, B, n]: where truncated, V (return units) of the episode's last observation, which
  /// bootstraps it (the next slot's observation is a new episode's); else 0
  std::vector<float> final_value;
  std::vector<float> advantage;    ///< [T, B, n]: GAE, then normalised (ppo.advantage_norm)
  std::vector<float> ret;          ///< [T, B, n]: advantage + value: the value's target

  /// Sizes every array (zeros).
  void resize(std::int64_t T, std::int64_t B, std::int64_t n, std::int64_t O, std::int64_t A, std::int64_t k);
  std::int64_t samples() const { return steps * envs; }  ///< env steps, T B
  std::int64_t at(std::int64_t t, std::int64_t b, std::int64_t i) const { return (t * envs + b) * agents + i; }
};

/// GAE over the rollout, per env and agent from the last step back:
///   delta_t = r_t + gamma V' - V_t,   A_t = delta_t + gamma lambda A_{t+1} (0 past an episode's end)
/// where V' is V_{t+1}, or 0 after a terminal step, or V(final obs) after a truncated one; then
/// ret = A + V. Writes r.advantage and r.ret (before any normalisation).
void compute_gae(PpoRollout& r, double gamma, double lambda);

/// Normalises r.advantage to mean 0 and std 1 over the whole rollout (every agent): (A - mean) /
/// (std + 1e-5), the std the unbiased one (torch's .std(), as MAPPO's buffer uses).
void normalise_advantages(PpoRollout& r);

/// MAPPO's ValueNorm (marlbenchmark/on-policy, utils/valuenorm.py): running means of x and x^2
/// with decay beta = 0.99999 and a debiasing term, so that mean and var follow every return
/// seen so far; var floored at 1e-2. V learns normalise(return) and acts on denormalise(V).
class ValueNorm {
 public:
  static constexpr double kBeta = 0.99999;
  /// One update with a batch of returns (their mean and mean square).
  void update(const float* x, std::int64_t count, std::int64_t stride = 1);
  double mean() const;
  double var() const;
  float normalise(float x) const;
  float denormalise(float y) const;

  // checkpoint access: (running_mean, running_mean_sq, debiasing_term)
  std::vector<double> state() const { return {mean_, mean_sq_, debias_}; }
  void set_state(const std::vector<double>& s);

 private:
  double mean_ = 0.0, mean_sq_ = 0.0, debias_ = 0.0;
};

}  // namespace spa
