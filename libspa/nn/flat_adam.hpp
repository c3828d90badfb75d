#pragma once
// Adam over one flat parameter array, as a single loop over raw floats. It computes what
// torch::optim::Adam computes (same moments, bias corrections and epsilon placement) but in one
// pass over the flat array, not a chain of tensor operations per parameter tensor, whose dispatch
// on small networks would be most of the optimiser's cost. Also the two other per-update passes over every parameter: the soft
// target update and the optional per-agent gradient-norm clipping.

#include <cstdint>
#include <vector>

namespace spa {

struct AdamOptions {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
};

/// Adam over a network's flat parameters, under either runtime: its state is the same flat
/// moments and step count (so that a checkpoint written under one runtime resumes under the
/// other), laid out like the parameters.
class Optimizer {
 public:
  Optimizer(std::int64_t size, AdamOptions options)
      : options_(options), m_(static_cast<std::size_t>(size), 0.0f), v_(static_cast<std::size_t>(size), 0.0f) {}
  virtual ~Optimizer() = default;
  Optimizer(const Optimizer&) = delete;
  Optimizer& operator=(const Optimizer&) = delete;

  /// One step of the network's parameters `params` from their gradients `grads` (the arrays the
  /// optimiser was made for).
  virtual void step(float* params, const float* grads) = 0;

  const AdamOptions& options() const { return options_; }
  std::int64_t size() const { return static_cast<std::int64_t>(m_.size()); }
  std::int64_t steps() const { return steps_; }
  // checkpoint access
  std::vector<float>& first_moment() { return m_; }
  std::vector<float>& second_moment() { return v_; }
  const std::vector<float>& first_moment() const { return m_; }
  const std::vector<float>& second_moment() const { return v_; }
  virtual void set_steps(std::int64_t steps) { steps_ = steps; }
  /// The learning rate of the steps to come (a schedule's; the moments are unchanged).
  virtual void set_lr(double lr) { options_.lr = lr; }

 protected:
  AdamOptions options_;
  std::vector<float> m_, v_;
  std::int64_t steps_ = 0;
};

class FlatAdam final : public Optimizer {
 public:
  FlatAdam(std::int64_t size, AdamOptions options) : Optimizer(size, options) {}

  /// params[k] -= lr / (1 - b1^t) * m[k] / (sqrt(v[k]) / sqrt(1 - b2^t) + eps).
  void step(float* params, const float* grads) override;
};

/// target <- target + tau (online - target), over `size` floats.
void soft_update(float* target, const float* online, std::int64_t size, double tau);

/// One parameter tensor's place in a flat array: agent a owns [offset + a * per_agent, +per_agent).
struct AgentSegment {
  std::int64_t offset, per_agent;
};

/// The mean over agents of each agent's global L2 gradient norm (a diagnostic: the actor's
/// gradient vanishes where its tanh output saturates).
double mean_grad_norm_per_agent(const float* grads, const std::vector<AgentSegment>& segments,
                                int num_agents);

/// Scales each agent's gradient so that its global L2 norm is at most max_norm (as
/// torch::nn::utils::clip_grad_norm_ with one call per agent network). Returns the mean over
/// agents of the norms before clipping.
double clip_grad_norm_per_agent(float* grads, const std::vector<AgentSegment>& segments,
                                int num_agents, double max_norm);

/// The builds of the two loops (flat_adam_kernel.hpp), for the tests that compare them; call
/// one only when the CPU has its instructions (cpu_has in cpu_isa.hpp).
namespace detail {
void adam_avx512(float* params, const float* grads, float* m, float* v, std::int64_t size,
                float b1, float b2, float one_minus_b1, float one_minus_b2, float inv_sqrt_bc2,
                float eps, float step_size);
void soft_update_avx512(float* target, const float* online, std::int64_t size, float t);
void adam_avx2(float* params, const float* grads, float* m, float* v, std::int64_t size,
              float b1, float b2, float one_minus_b1, float one_minus_b2, float inv_sqrt_bc2,
              float eps, float step_size);
void soft_update_avx2(float* target, const float* online, std::int64_t size, float t);
void adam_baseline(float* params, const float* grads, float* m, float* v, std::int64_t size,
                  float b1, float b2, float one_minus_b1, float one_minus_b2, float inv_sqrt_bc2,
                  float eps, float step_size);
void soft_update_baseline(float* target, const float* online, std::int64_t size, float t);
}  // namespace detail

}  // namespace spa
