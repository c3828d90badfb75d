#pragma once
// The agents' networks as one batched module: agent a's layer k is weight_k[a] [in, out] and
// bias_k[a] [1, out], so a layer of all agents is one baddbmm on [n_agents, rows, in] inputs.
// Every parameter is a view into one flat buffer (and every gradient into a second one), so the
// optimiser, the soft target update and the checkpoints see each network group as one array.
//
// Besides forward() (plain torch ops, differentiable if the caller wants autograd), the module
// offers forward(x, tape) + backward(tape, ...): the backward pass of a tanh MLP written out by
// hand, on raw floats through small_gemm.hpp and fast_math.hpp. On tiny batches the cost of a
// torch operator is mostly dispatch around the arithmetic, and autograd's graph bookkeeping more
// so (see docs/performance.md); this path calls no torch operator at all.

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "core/rng.hpp"
#include "learn/flat_adam.hpp"

namespace spa {

struct BatchedMlpOptions {
  BatchedMlpOptions(std::int64_t num_agents, std::int64_t in_features,
                    std::vector<std::int64_t> hidden, std::int64_t out_features)
      : num_agents_(num_agents), in_features_(in_features), hidden_(std::move(hidden)),
        out_features_(out_features) {}
  TORCH_ARG(std::int64_t, num_agents);
  TORCH_ARG(std::int64_t, in_features);
  TORCH_ARG(std::vector<std::int64_t>, hidden);  ///< widths of the tanh hidden layers
  TORCH_ARG(std::int64_t, out_features);
  TORCH_ARG(bool, tanh_output) = false;          ///< squash the output into [-1, 1]
};

/// What a forward pass keeps for backward. Reused between calls of the same shape, so that a
/// training step allocates nothing after the first.
struct MlpTape {
  std::vector<torch::Tensor> act;   ///< act[0] = input, act[k + 1] = output of layer k
  torch::Tensor out_pre;            ///< the last layer before its tanh (tanh_output only)
  std::vector<torch::Tensor> grad_pre;  ///< backward scratch: dL/d(pre-activation), per layer
  std::vector<torch::Tensor> grad_in;   ///< backward scratch: dL/d(layer input), per layer
  std::vector<float> weight_t;          ///< backward scratch: one agent's W^T [out, in]
};

class BatchedMlpImpl : public torch::nn::Module {
 public:
  explicit BatchedMlpImpl(BatchedMlpOptions options);

  /// Registers weight_k [n, in, out] and bias_k [n, 1, out] as views of one flat buffer.
  void reset();
  /// LibTorch's default Linear initialisation, agent by agent: weight and bias uniform in
  /// +-1/sqrt(fan_in). Drawn from `rng`, so that initial weights are a function of the run seed.
  void reset_parameters(Rng& rng);

  /// x [n, rows, in] -> [n, rows, out].
  torch::Tensor forward(const torch::Tensor& x);
  /// Same, keeping the activations in `tape`; the returned tensor is tape.act.back().
  const torch::Tensor& forward(const torch::Tensor& x, MlpTape& tape);
  /// Backward of forward(x, tape) over the first `rows` rows (all when rows < 0).
  ///   grad_out [n, rows, out]: dL/d(output), or dL/d(pre-tanh output) when `grad_is_pre`.
  ///   Writes dL/dparameters into grad_flat() unless `param_grads` is false, and returns
  ///   dL/dx [n, rows, in] when `input_grad` (else an undefined tensor).
  torch::Tensor backward(MlpTape& tape, const torch::Tensor& grad_out, bool param_grads,
                         bool input_grad, std::int64_t rows = -1, bool grad_is_pre = false);

  const BatchedMlpOptions& options() const { return options_; }
  std::int64_t num_layers() const { return static_cast<std::int64_t>(weights_.size()); }
  const torch::Tensor& weight(std::int64_t k) const { return weights_[k]; }
  const torch::Tensor& bias(std::int64_t k) const { return biases_[k]; }
  torch::Tensor& flat() { return flat_; }
  const torch::Tensor& flat() const { return flat_; }
  torch::Tensor& grad_flat() { return grad_flat_; }
  /// Where agent a's share of each parameter tensor lies in the flat buffer: for segment s,
  /// agent a owns [offset_s + a * per_agent_s, + per_agent_s).
  using Segment = AgentSegment;
  const std::vector<Segment>& segments() const { return segments_; }

 private:
  BatchedMlpOptions options_;
  torch::Tensor flat_, grad_flat_;
  std::vector<torch::Tensor> weights_, biases_, weight_grads_, bias_grads_;
  std::vector<Segment> segments_;
};
TORCH_MODULE(BatchedMlp);

/// A copy with its own parameters (the target networks, evaluation policies).
BatchedMlp copy_of(const BatchedMlp& net);

/// Agent a's network as a torch::nn::Sequential of Linear and Tanh layers (tests, baselines).
torch::nn::Sequential unbatched_agent(const BatchedMlp& net, std::int64_t agent);

}  // namespace spa
