#pragma once
// The layers the learners' networks are made of. Each owns its forward and its backward pass
// over [groups, rows, features] tensors (tensor.hpp), written on raw floats through the
// kernels (small_gemm.hpp, fast_math.hpp), as RLtools composes its layers: no graph, no
// autograd, nothing allocated once the shapes have been seen. A network (mlp.hpp) chains them
// and keeps what each backward needs on a tape.
//
// A backward may cover only the first `rows` of the R rows per group its forward ran on (the
// actor's critic pass evaluates Q_pi and Q_mu in one forward and differentiates Q_pi alone).
// Every product is small_gemm's single FMA chain in a fixed order, so a layer gives the same
// bits on every ISA and whatever else is computed beside it.

#include <cstdint>
#include <string>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/nn/parameters.hpp"
#include "spa/nn/tensor.hpp"

namespace spa::nn {

/// z = x W_g + b_g per group g: weight [in, out] (used as x @ W), bias [1, out]. Parameters of
/// one group are shared by every group of x (one network for all agents): the forward applies
/// them to each, the backward sums the groups' gradients.
class Dense {
 public:
  /// Registers `<name>.weight` and `<name>.bias` in `params`.
  Dense(Parameters& params, const std::string& name, std::int64_t in, std::int64_t out);
  std::int64_t in() const { return in_; }
  std::int64_t out() const { return out_; }

  /// LibTorch's Linear initialisation for group g: weight, then bias, uniform in
  /// +-1/sqrt(in), drawn from rng in that order.
  void init_group(Parameters& params, std::int64_t g, Rng& rng) const;
  /// x [G, R, in] -> z [G, R, out] (resized).
  void forward(const Parameters& params, const Tensor3& x, Tensor3& z) const;
  /// g_z [G, rows, out] (rows <= x.rows) -> dL/dW, dL/db into params' gradients when
  /// `param_grads` (overwritten, not accumulated), and dL/dx [G, rows, in] into *g_x when g_x
  /// is not null. `scratch` holds one group's W^T.
  void backward(Parameters& params, const Tensor3& x, const Tensor3& g_z, bool param_grads,
                Tensor3* g_x, std::vector<float>& scratch) const;

 private:
  std::int64_t in_, out_, weight_, bias_;  // weight_, bias_: indices into params
};

/// y = tanh(z), elementwise.
struct Tanh {
  /// z -> y (resized; y may be z).
  static void forward(const Tensor3& z, Tensor3& y);
  /// g_y [G, rows, C], y [G, R, C] from the forward (rows <= R) -> g_z = g_y (1 - y^2)
  /// [G, rows, C] (resized; g_z may be g_y).
  static void backward(const Tensor3& g_y, const Tensor3& y, Tensor3& g_z);
};

/// The order-free pooling of a set encoder: each output row is the mean of `set_size`
/// consecutive input rows, over those the mask marks present (an absent member changes nothing;
/// a row with none present is zero). x [G, R * K, C] -> y [G, R, C].
class MeanPool {
 public:
  explicit MeanPool(std::int64_t set_size);
  std::int64_t set_size() const { return k_; }
  /// mask: [G, R * K] of 1 (present) or 0 (absent), or null for all present.
  void forward(const Tensor3& x, const Tensor3* mask, Tensor3& y) const;
  /// g_y [G, R, C] -> g_x [G, R * K, C] (resized): m / count * g_y for each member. The mask is
  /// the forward's; g_y may cover only the first R of its rows per group.
  void backward(const Tensor3& g_y, const Tensor3* mask, Tensor3& g_x) const;

 private:
  std::int64_t k_;
};

/// Concatenation along the features: y = [x_0 | x_1 | ...], all [G, R, C_p] -> [G, R, sum C_p].
struct Concat {
  static void forward(const std::vector<const Tensor3*>& parts, Tensor3& y);
  /// The backward of part p: columns [begin, begin + count) of g_y -> g_x [G, rows, count].
  static void backward(const Tensor3& g_y, std::int64_t begin, std::int64_t count, Tensor3& g_x);
};

}  // namespace spa::nn
