// The baseline x86-64 build of flat_adam_kernel.hpp's loops and the dispatch to the build
// cpu_isa() chose.

#include "spa/nn/flat_adam.hpp"

#include <cmath>

#include "spa/nn/cpu_isa.hpp"
#include "spa/nn/flat_adam_kernel.hpp"

namespace spa {

namespace detail {

void adam_baseline(float* params, const float* grads, float* m, float* v, std::int64_t size,
                   float b1, float b2, float one_minus_b1, float one_minus_b2, float inv_sqrt_bc2,
                   float eps, float step_size) {
  adam_kernel(params, grads, m, v, size, b1, b2, one_minus_b1, one_minus_b2, inv_sqrt_bc2, eps,
              step_size);
}

void soft_update_baseline(float* target, const float* online, std::int64_t size, float t) {
  soft_update_kernel(target, online, size, t);
}

}  // namespace detail

void FlatAdam::step(float* params, const float* grads) {
  ++steps_;
  const double bias_correction1 = 1.0 - std::pow(options_.beta1, static_cast<double>(steps_));
  const double bias_correction2 = 1.0 - std::pow(options_.beta2, static_cast<double>(steps_));
  const float b1 = static_cast<float>(options_.beta1);
  const float b2 = static_cast<float>(options_.beta2);
  const float one_minus_b1 = static_cast<float>(1.0 - options_.beta1);
  const float one_minus_b2 = static_cast<float>(1.0 - options_.beta2);
  const float inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(bias_correction2));
  const float eps = static_cast<float>(options_.eps);
  const float step_size = static_cast<float>(options_.lr / bias_correction1);
  auto* adam = cpu_isa() == CpuIsa::kAvx512 ? detail::adam_avx512
               : cpu_isa() == CpuIsa::kAvx2   ? detail::adam_avx2
                                              : detail::adam_baseline;
  adam(params, grads, m_.data(), v_.data(), size(), b1, b2, one_minus_b1, one_minus_b2,
       inv_sqrt_bc2, eps, step_size);
}

void soft_update(float* target, const float* online, std::int64_t size, double tau) {
  auto* update = cpu_isa() == CpuIsa::kAvx512 ? detail::soft_update_avx512
                 : cpu_isa() == CpuIsa::kAvx2   ? detail::soft_update_avx2
                                                : detail::soft_update_baseline;
  update(target, online, size, static_cast<float>(tau));
}

namespace {

// x86 clones of sum_of_squares, one per ISA, picked at load time; other targets (ARM) build the
// one loop
#if defined(__x86_64__) || defined(__i386__)
#define SPA_ISA_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define SPA_ISA_CLONES
#endif

// sum of squares in eight independent partial sums (vectorised; one chain would wait on every
// add). Every ISA's clone gives the same bits with or without contraction: a float's square is
// exact in a double, so a fused and an unfused multiply-add round alike
SPA_ISA_CLONES double sum_of_squares(
    const float* g, std::int64_t n) {
  double part[8] = {};
  std::int64_t e = 0;
  for (; e + 8 <= n; e += 8)
    for (int j = 0; j < 8; ++j) part[j] += static_cast<double>(g[e + j]) * g[e + j];
  double sq = 0.0;
  for (; e < n; ++e) sq += static_cast<double>(g[e]) * g[e];
  for (double p : part) sq += p;
  return sq;
}

double agent_norm(const float* grads, const std::vector<AgentSegment>& segments, int a) {
  double sq = 0.0;
  for (const auto& s : segments) sq += sum_of_squares(grads + s.offset + a * s.per_agent, s.per_agent);
  return std::sqrt(sq);
}

}  // namespace

double mean_grad_norm_per_agent(const float* grads, const std::vector<AgentSegment>& segments,
                                int num_agents) {
  double mean_norm = 0.0;
  for (int a = 0; a < num_agents; ++a) mean_norm += agent_norm(grads, segments, a) / num_agents;
  return mean_norm;
}

double clip_grad_norm_per_agent(float* grads, const std::vector<AgentSegment>& segments,
                                int num_agents, double max_norm) {
  double mean_norm = 0.0;
  for (int a = 0; a < num_agents; ++a) {
    const double norm = agent_norm(grads, segments, a);
    mean_norm += norm / num_agents;
    // the same 1e-6 guard as torch's clip_grad_norm_
    const double scale = max_norm / (norm + 1e-6);
    if (scale >= 1.0) continue;
    for (const auto& s : segments) {
      float* g = grads + s.offset + a * s.per_agent;
      for (std::int64_t e = 0; e < s.per_agent; ++e) g[e] = static_cast<float>(g[e] * scale);
    }
  }
  return mean_norm;
}

}  // namespace spa
