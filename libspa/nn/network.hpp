#pragma once
// The one interface every network of the learners implements, whatever runs it: this library's
// own layers (nn::Mlp: the per-agent MLP and the set network) or LibTorch's torch::nn modules
// and autograd (libspa/learn_torch: the same networks and the attention critic). The learner,
// behaviour cloning, the checkpoints and the trained-actor policy see only this.
//
// A network's parameters are always an nn::Parameters (named tensors in one flat array of values
// and one of gradients), so the optimiser, the soft target update, the gradient clipping and the
// checkpoints read them the same way under every runtime; a torch network's modules hold views of
// that array. The learner computes dL/d(output) of every loss itself (closed forms, learner.cpp)
// and asks the network for the rest of the chain rule: forward records what the backward needs
// on a Tape, backward turns dL/d(output) into dL/d(parameters) and, when asked, dL/d(input).

#include <cstdint>
#include <memory>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/nn/parameters.hpp"
#include "spa/nn/tensor.hpp"

namespace spa::nn {

/// The inputs of a network (SPEC 7's sizes): an MLP over the row, or an MLP whose input ends in a
/// set of records, pooled by mean (the set network) or by attention (the attention critic).
struct SetInput {
  std::int64_t members = 0;            ///< records per row (0: no set)
  std::int64_t member_in = 0;          ///< columns per record
  std::int64_t presence = -1;          ///< the record's column holding 1 (present) or 0; -1: all present
  std::vector<std::int64_t> encoder;   ///< the encoder's widths; the last is the pooled width
  /// 0: mean pooling (DeepSets); H > 0: H attention heads over the records (MAAC), the own
  /// columns' encoding the query (a network only the torch runtime has)
  std::int64_t heads = 0;
};

struct MlpShape {
  std::int64_t groups = 1;
  std::int64_t in = 1;               ///< the whole input row, the set's records included
  std::vector<std::int64_t> hidden;  ///< widths of the tanh hidden layers
  std::int64_t out = 1;
  bool tanh_output = false;          ///< squash the output into [-1, 1]
  SetInput set;
};

/// What a forward pass keeps for its backward; each runtime has its own. Reused between calls.
struct Tape {
  virtual ~Tape() = default;
};

class Network {
 public:
  virtual ~Network() = default;

  /// A network of the same shape and runtime with its own parameters, equal to these (a target
  /// network).
  virtual std::unique_ptr<Network> clone() const = 0;
  /// A tape for this network's passes.
  virtual std::unique_ptr<Tape> make_tape() const = 0;
  /// LibTorch's default Linear initialisation, group by group and layer by layer, from rng (the
  /// same draws under every runtime).
  virtual void reset_parameters(Rng& rng) = 0;
  /// x [G, R, in] -> [G, R, out]. x must outlive the backward. G equals the network's groups, or
  /// is any number for a network of one group. The result lives until the tape's next forward.
  virtual const Tensor3& forward(const Tensor3& x, Tape& tape) const = 0;
  /// forward(x, tape) when no backward follows (target networks, acting): the same values; a
  /// runtime may skip recording what a backward would need (torch: no autograd graph).
  virtual const Tensor3& evaluate(const Tensor3& x, Tape& tape) const { return forward(x, tape); }
  /// The backward of forward(x, tape) over the first grad_out.rows rows of each group: grad_out
  /// [G, rows, out] is dL/d(output), or dL/d(pre-tanh output) when `grad_is_pre`. Writes
  /// dL/dparameters into params().grads() when `param_grads` (overwritten; a shared network:
  /// summed over the input's groups), and returns dL/dx [G, rows, in] when `input_grad` (else
  /// null).
  virtual const Tensor3* backward(Tape& tape, const Tensor3& grad_out, bool param_grads,
                                  bool input_grad, bool grad_is_pre = false) = 0;
  /// The last forward's output before the output tanh (tanh_output networks).
  virtual const Tensor3& pre_output(const Tape& tape) const = 0;

  virtual const MlpShape& shape() const = 0;
  virtual Parameters& params() = 0;
  virtual const Parameters& params() const = 0;

  std::int64_t num_layers() const { return static_cast<std::int64_t>(shape().hidden.size()) + 1; }
  bool has_set() const { return shape().set.members > 0; }
  /// Columns before the set (all of them without one).
  std::int64_t own_in() const { return shape().in - shape().set.members * shape().set.member_in; }
};

}  // namespace spa::nn
