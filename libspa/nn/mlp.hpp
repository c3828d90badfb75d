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
#include <memory>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/nn/layers.hpp"
#include "spa/nn/network.hpp"
#include "spa/nn/parameters.hpp"
#include "spa/nn/tensor.hpp"

namespace spa::nn {

/// What a forward pass keeps for its backward; reused between calls of the same shape.
struct MlpTape final : Tape {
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

class Mlp final : public Network {
 public:
  explicit Mlp(MlpShape shape);

  std::unique_ptr<Network> clone() const override { return std::make_unique<Mlp>(*this); }
  std::unique_ptr<Tape> make_tape() const override { return std::make_unique<MlpTape>(); }
  /// LibTorch's default Linear initialisation, group by group and layer by layer (the
  /// encoder's first), from rng.
  void reset_parameters(Rng& rng) override;
  /// x [G, R, in] -> tape.out.back() [G, R, out] (Network::forward; tape an MlpTape).
  const Tensor3& forward(const Tensor3& x, Tape& tape) const override;
  const Tensor3* backward(Tape& tape, const Tensor3& grad_out, bool param_grads,
                          bool input_grad, bool grad_is_pre = false) override;
  const Tensor3& pre_output(const Tape& tape) const override;

  const MlpShape& shape() const override { return shape_; }
  Parameters& params() override { return params_; }
  const Parameters& params() const override { return params_; }

 private:
  MlpShape shape_;
  Parameters params_;
  std::vector<Dense> encoder_, layers_;
  MeanPool pool_;
};

}  // namespace spa::nn
