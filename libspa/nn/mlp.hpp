#pragma once
// A tanh MLP per group, made of Dense and Tanh layers (layers.hpp): the actors and critics of
// SPEC 7. Group g (an agent) has its own weights; a network shared by every agent is one group
// over all agents' rows. Parameters are named layer<k>.weight [in, out] and layer<k>.bias
// [1, out], in layer order, weight before bias: the flat layout of the checkpoints and of the
// exported actors.

#include <cstdint>
#include <vector>

#include "core/rng.hpp"
#include "nn/layers.hpp"
#include "nn/parameters.hpp"
#include "nn/tensor.hpp"

namespace spa::nn {

struct MlpShape {
  std::int64_t groups = 1;
  std::int64_t in = 1;
  std::vector<std::int64_t> hidden;  ///< widths of the tanh hidden layers
  std::int64_t out = 1;
  bool tanh_output = false;          ///< squash the output into [-1, 1]
};

/// What a forward pass keeps for its backward; reused between calls of the same shape.
struct MlpTape {
  const Tensor3* input = nullptr;
  std::vector<Tensor3> out;       ///< out[k]: the output of layer k (after its tanh, if any)
  Tensor3 out_pre;                ///< the last layer before its tanh (tanh_output only)
  std::vector<Tensor3> grad_pre;  ///< backward scratch: dL/d(pre-activation) per layer
  std::vector<Tensor3> grad_in;   ///< backward scratch: dL/d(layer input) per layer
  std::vector<float> scratch;     ///< backward scratch: one group's W^T
};

class Mlp {
 public:
  explicit Mlp(MlpShape shape);

  /// LibTorch's default Linear initialisation, group by group and layer by layer, from rng.
  void reset_parameters(Rng& rng);
  /// x [G, R, in] -> tape.out.back() [G, R, out]. x must outlive the backward.
  const Tensor3& forward(const Tensor3& x, MlpTape& tape) const;
  /// The backward of forward(x, tape) over the first grad_out.rows rows of each group:
  /// grad_out [G, rows, out] is dL/d(output), or dL/d(pre-tanh output) when `grad_is_pre`.
  /// Writes dL/dparameters into params().grads() when `param_grads`, and returns dL/dx
  /// [G, rows, in] when `input_grad` (else null).
  const Tensor3* backward(MlpTape& tape, const Tensor3& grad_out, bool param_grads,
                          bool input_grad, bool grad_is_pre = false);

  const MlpShape& shape() const { return shape_; }
  std::int64_t num_layers() const { return static_cast<std::int64_t>(layers_.size()); }
  Parameters& params() { return params_; }
  const Parameters& params() const { return params_; }

 private:
  MlpShape shape_;
  Parameters params_;
  std::vector<Dense> layers_;
};

}  // namespace spa::nn
