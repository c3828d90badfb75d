#pragma once
// A network's parameters: named tensors of shape [groups, rows, cols] laid end to end in one flat
// array of values and one of gradients. The optimiser, the soft target update and the gradient
// clipping see the whole network as one array (flat_adam.hpp); checkpoints and tests see it as
// named tensors (the layers register "layer0.weight", "layer0.bias", ...), so a checkpoint is
// read by name and a shape mismatch is reported by name.

#include <cstdint>
#include <string>
#include <vector>

#include "spa/nn/flat_adam.hpp"

namespace spa::nn {

/// One parameter tensor: group g's [rows, cols] block starts at offset + g * rows * cols.
struct ParamTensor {
  std::string name;
  std::int64_t rows, cols, offset;
  std::int64_t per_group() const { return rows * cols; }
};

class Parameters {
 public:
  explicit Parameters(std::int64_t groups) : groups_(groups) {}

  /// Appends a zero tensor [groups, rows, cols]; returns its index. Names are unique.
  std::int64_t add(std::string name, std::int64_t rows, std::int64_t cols);

  std::int64_t groups() const { return groups_; }
  std::int64_t size() const { return static_cast<std::int64_t>(values_.size()); }
  const std::vector<ParamTensor>& tensors() const { return tensors_; }
  /// The tensor called `name`; std::invalid_argument naming it and the tensors there are.
  const ParamTensor& tensor(const std::string& name) const;

  float* values() { return values_.data(); }
  const float* values() const { return values_.data(); }
  float* grads() { return grads_.data(); }
  const float* grads() const { return grads_.data(); }
  /// Group g's block of tensor k, in the values or in the gradients.
  float* value(std::int64_t k, std::int64_t g) { return values_.data() + block(k, g); }
  const float* value(std::int64_t k, std::int64_t g) const { return values_.data() + block(k, g); }
  float* grad(std::int64_t k, std::int64_t g) { return grads_.data() + block(k, g); }

  /// Every tensor's place as FlatAdam's per-agent segments (for the clipping and the norms).
  std::vector<AgentSegment> segments() const;
  /// Copies another network's values (same tensors, same shapes: std::invalid_argument else).
  void copy_values_from(const Parameters& other);
  /// A network shared by `agents` agents (one group) steps on the mean of their losses, but its
  /// backward passes sum their gradients: multiplies them by 1 / agents. A per-agent network
  /// (groups() == agents), or one agent, is left as it is.
  void average_shared_grads(std::int64_t agents);

 private:
  std::int64_t block(std::int64_t k, std::int64_t g) const {
    return tensors_[k].offset + g * tensors_[k].per_group();
  }
  std::int64_t groups_;
  std::vector<ParamTensor> tensors_;
  std::vector<float> values_, grads_;
};

}  // namespace spa::nn
