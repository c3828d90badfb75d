#pragma once
// A tanh MLP per group, made of Dense and Tanh layers (layers.hpp): the actors and critics of
// SPEC 7. Group g (an agent) has its own weights; a network of one group is shared by every
// group of its input (one network for all agents). Parameters are named layer<k>.weight
// [in, out] and layer<k>.bias [1, out], in layer order, weight before bias: the flat layout of
// the checkpoints and of the exported actors.
//
// Optionally the input ends in a set (MlpShape::set, the DeepSets form rho(own, mean phi(m))):
// each row is `own` columns followed by `members` records of `member_in` columns; an encoder
// MLP phi (tanh after every layer, parameters encoder.layer<k>.*) maps every record, the
// records marked present are mean-pooled (nn::MeanPool), and the MLP proper reads the own
// columns beside that pooled summary. The output then depends neither on the records' order
// nor on the padding records, and the parameters not on how many records there are.

#include <cstdint>
#include <vector>

#include "core/rng.hpp"
#include "nn/layers.hpp"
#include "nn/parameters.hpp"
#include "nn/tensor.hpp"

namespace spa::nn {

/// The set at the end of an input row (members = 0: none).
struct SetInput {
  std::int64_t members = 0;            ///< records per row
  std::int64_t member_in = 0;          ///< columns per record
  std::int64_t presence = -1;          ///< the record's column holding 1 (present) or 0; -1: all present
  std::vector<std::int64_t> encoder;   ///< the encoder's widths; the last is the pooled width
};

struct MlpShape {
  std::int64_t groups = 1;
  std::int64_t in = 1;               ///< the whole input row, the set's records included
  std::vector<std::int64_t> hidden;  ///< widths of the tanh hidden layers
  std::int64_t out = 1;
  bool tanh_output = false;          ///< squash the output into [-1, 1]
  SetInput set;
};

/// What a forward pass keeps for its backward; reused between calls of the same shape.
struct MlpTape {
  const Tensor3* input = nullptr;
  std::vector<Tensor3> out;       ///< out[k]: the output of layer k (after its tanh, if any)
  Tensor3 out_pre;                ///< the last layer before its tanh (tanh_output only)
  std::vector<Tensor3> grad_pre;  ///< backward scratch: dL/d(pre-activation) per layer
  std::vector<Tensor3> grad_in;   ///< backward scratch: dL/d(layer input) per layer
  std::vector<float> scratch;     ///< backward scratch: one group's W^T
  // a set input only: the records [G, R * members, member_in], their mask [G, R * members, 1],
  // the encoder's outputs, the pooled summary, the MLP's input (own | pooled), backward scratch
  Tensor3 own, members, mask, pooled, joined, grad_pooled, grad_encoded, grad_input;
  std::vector<Tensor3> encoder_out, encoder_grad_pre, encoder_grad_in;
};

class Mlp {
 public:
  explicit Mlp(MlpShape shape);

  /// LibTorch's default Linear initialisation, group by group and layer by layer (the
  /// encoder's first), from rng.
  void reset_parameters(Rng& rng);
  /// x [G, R, in] -> tape.out.back() [G, R, out]. x must outlive the backward. G equals the
  /// network's groups, or is any number for a network of one group.
  const Tensor3& forward(const Tensor3& x, MlpTape& tape) const;
  /// The backward of forward(x, tape) over the first grad_out.rows rows of each group:
  /// grad_out [G, rows, out] is dL/d(output), or dL/d(pre-tanh output) when `grad_is_pre`.
  /// Writes dL/dparameters into params().grads() when `param_grads` (a shared network: summed
  /// over the input's groups), and returns dL/dx [G, rows, in] when `input_grad` (else null).
  const Tensor3* backward(MlpTape& tape, const Tensor3& grad_out, bool param_grads,
                          bool input_grad, bool grad_is_pre = false);

  const MlpShape& shape() const { return shape_; }
  std::int64_t num_layers() const { return static_cast<std::int64_t>(layers_.size()); }
  bool has_set() const { return shape_.set.members > 0; }
  /// Columns before the set (all of them without one).
  std::int64_t own_in() const { return shape_.in - shape_.set.members * shape_.set.member_in; }
  Parameters& params() { return params_; }
  const Parameters& params() const { return params_; }

 private:
  MlpShape shape_;
  Parameters params_;
  std::vector<Dense> encoder_, layers_;
  MeanPool pool_;
};

}  // namespace spa::nn
