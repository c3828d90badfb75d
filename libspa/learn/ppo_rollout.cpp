#include "spa/learn/ppo_rollout.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace spa {

void PpoRollout::resize(std::int64_t T, std::int64_t B, std::int64_t n, std::int64_t O, std::int64_t A,
                        std::int64_t k) {
  steps = T, envs = B, agents = n, obs_dim = O, act_dim = A, records = k;
  const auto per = [&](std::int64_t slots, std::int64_t width) { return static_cast<std::size_t>(slots * B * n * width); };
  obs.assign(per(T + 1, O), 0.0f);
  ids.assign(per(T + 1, k), -1);
  pre.assign(per(T, A), 0.0f);
  eps.assign(per(T, A), 0.0f);
  logp.assign(per(T, 1), 0.0f);
  value_raw.assign(per(T, 1), 0.0f);
  value.assign(per(T + 1, 1), 0.0f);
  reward.assign(per(T, 1), 0.0f);
  terminated.assign(static_cast<std::size_t>(T * B), 0);
  truncated.assign(static_cast<std::size_t>(T * B), 0);
  final_value.assign(per(T, 1), 0.0f);
  advantage.assign(per(T, 1), 0.0f);
  ret.assign(per(T, 1), 0.0f);
}

void compute_gae(PpoRollout& r, double gamma, double lambda) {
  const std::int64_t T = r.steps, B = r.envs, n = r.agents;
  const auto g = static_cast<float>(gamma), gl = static_cast<float>(gamma * lambda);
  for (std::int64_t b = 0; b < B; ++b) {
    for (std::int64_t i = 0; i < n; ++i) {
      float next_advantage = 0.0f;
      for (std::int64_t t = T - 1; t >= 0; --t) {
        const std::int64_t e = r.at(t, b, i);
        const std::size_t step = static_cast<std::size_t>(t * B + b);
        // the value after step t: the next slot's, unless step t ended the episode (the next
        // slot is then a new episode's first observation)
        float next_value = r.value[static_cast<std::size_t>(r.at(t + 1, b, i))];
        bool continues = true;
        if (r.terminated[step]) {
          next_value = 0.0f;  // a terminal state: nothing to bootstrap
          continues = false;
        } else if (r.truncated[step]) {
          next_value = r.final_value[static_cast<std::size_t>(e)];  // a time limit: bootstrap, then stop
          continues = false;
        }
        const float delta = r.reward[static_cast<std::size_t>(e)] + g * next_value - r.value[static_cast<std::size_t>(e)];
        const float a = delta + (continues ? gl * next_advantage : 0.0f);
        r.advantage[static_cast<std::size_t>(e)] = a;
        r.ret[static_cast<std::size_t>(e)] = a + r.value[static_cast<std::size_t>(e)];
        next_advantage = a;
      }
    }
  }
}

void normalise_advantages(PpoRollout& r) {
  const std::size_t count = r.advantage.size();
  if (count < 2) return;
  double sum = 0.0;
  for (float a : r.advantage) sum += a;
  const double mean = sum / static_cast<double>(count);
  double sq = 0.0;
  for (float a : r.advantage) sq += (a - mean) * (a - mean);
  const double std_dev = std::sqrt(sq / static_cast<double>(count - 1));
  const double scale = 1.0 / (std_dev + 1e-5);
  for (float& a : r.advantage) a = static_cast<float>((a - mean) * scale);
}

void ValueNorm::update(const float* x, std::int64_t count, std::int64_t stride) {
  if (count < 1) return;
  double sum = 0.0, sum_sq = 0.0;
  for (std::int64_t k = 0; k < count; ++k) {
    const double v = x[k * stride];
    sum += v;
    sum_sq += v * v;
  }
  const double batch_mean = sum / static_cast<double>(count), batch_sq = sum_sq / static_cast<double>(count);
  mean_ = kBeta * mean_ + (1.0 - kBeta) * batch_mean;
  mean_sq_ = kBeta * mean_sq_ + (1.0 - kBeta) * batch_sq;
  debias_ = kBeta * debias_ + (1.0 - kBeta);
}

double ValueNorm::mean() const { return mean_ / std::max(debias_, 1e-5); }

double ValueNorm::var() const {
  const double m = mean();
  return std::max(mean_sq_ / std::max(debias_, 1e-5) - m * m, 1e-2);
}

float ValueNorm::normalise(float x) const { return static_cast<float>((x - mean()) / std::sqrt(var())); }

float ValueNorm::denormalise(float y) const { return static_cast<float>(y * std::sqrt(var()) + mean()); }

void ValueNorm::set_state(const std::vector<double>& s) {
  if (s.size() != 3 || !std::all_of(s.begin(), s.end(), [](double v) { return std::isfinite(v); }))
    throw std::invalid_argument("a value normaliser's state is 3 finite numbers, got " + std::to_string(s.size()));
  mean_ = s[0], mean_sq_ = s[1], debias_ = s[2];
}

}  // namespace spa
