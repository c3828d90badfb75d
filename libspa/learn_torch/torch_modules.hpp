#pragma once
// The torch backend's networks as torch::nn modules. Each is batched across agents: every tensor
// is [groups, rows, features], group g an agent, and a layer is one torch::baddbmm for all of
// them. A module's parameters are views of an nn::Parameters' flat array (the tensor of the same
// name, [groups, in, out] and [groups, 1, out]), so that checkpoints, the soft target update and
// the gradient clipping read them as they read the native runtime's, and a network trained under
// one runtime runs under the other. Its named_parameters() are the checkpoint's names
// ("layer0.weight", "encoder.layer0.bias", ...). Includes torch: for spa::learn_torch's sources.

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "spa/nn/network.hpp"

namespace spa::torch_nn {

/// tanh as an autograd function over the native runtime's kernel (nn/fast_math.hpp: |error| <
/// 1e-6, the same bits as the native layers): torch::tanh's SLEEF kernel was the largest single
/// cost of a torch update on these sizes. Backward: g (1 - y^2).
torch::Tensor tanh(const torch::Tensor& x);

/// nn::Parameters tensor `name` (values, or an array laid out like them) as [groups, rows, cols].
torch::Tensor view_of(const nn::Parameters& params, const std::string& name, const float* data);

/// z = x W_g + b_g for every group g at once. A layer of one group is shared by every group of x.
struct GroupedLinearImpl : torch::nn::Module {
  /// The views of `prefix`.weight and `prefix`.bias of params.
  GroupedLinearImpl(nn::Parameters& params, const std::string& prefix);
  /// x [G, R, in] -> [G, R, out]
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor weight, bias;
};
TORCH_MODULE(GroupedLinear);

/// Layers `prefix`layer0 .. layer<count-1> with a tanh after each but the last (and after the
/// last too when tanh_last).
struct TanhStackImpl : torch::nn::Module {
  TanhStackImpl(nn::Parameters& params, const std::string& prefix, std::int64_t count, bool tanh_last);
  torch::Tensor forward(torch::Tensor x);
  std::vector<GroupedLinear> layers;
  bool tanh_last;
};
TORCH_MODULE(TanhStack);

/// What every network module returns: its output before the output tanh.
struct NetworkModule : torch::nn::Module {
  virtual torch::Tensor forward(const torch::Tensor& x) = 0;
};

/// nn::Mlp's per-agent (or shared) MLP: layer<k>.
struct MlpNet : NetworkModule {
  MlpNet(nn::Parameters& params, const nn::MlpShape& shape);
  torch::Tensor forward(const torch::Tensor& x) override;
  TanhStack mlp{nullptr};
};

/// The records of a set input: [G, R * K, M] from x [G, R, in], and their presence [G, R, K, 1]
/// (a constant of the input: no gradient flows through it).
struct SplitSet {
  torch::Tensor own, records, mask;
};
SplitSet split_set(const torch::Tensor& x, const nn::MlpShape& shape);

/// nn::Mlp with a set input (the DeepSets form): encoder.layer<k> maps every record, the records
/// present are mean-pooled, and layer<k> reads (own columns | pooled).
struct SetNet : NetworkModule {
  SetNet(nn::Parameters& params, const nn::MlpShape& shape);
  torch::Tensor forward(const torch::Tensor& x) override;
  nn::MlpShape shape;
  TanhStack encoder{nullptr}, mlp{nullptr};
};

/// The attention critic (MAAC, Iqbal and Sha 2019), over the set network's row: every record is
/// encoded (encoder.layer<k>, as the set network's), the own columns (o_i, a_i) too
/// (own_encoder.layer<k>); per head h, the own encoding's query q_h (attention.query) is scored
/// against each present record's key k_hj (attention.key) as q_h . k_hj / sqrt(d), softmax over
/// the records, and the head's summary is the weighted sum of the records' values
/// v_hj = tanh(attention.value e_j). layer<k> reads (own columns | the heads' summaries), as the
/// set network's MLP reads (own columns | mean). No record present: the summary is zero.
struct AttentionNet : NetworkModule {
  AttentionNet(nn::Parameters& params, const nn::MlpShape& shape);
  torch::Tensor forward(const torch::Tensor& x) override;
  nn::MlpShape shape;
  TanhStack encoder{nullptr}, own_encoder{nullptr}, mlp{nullptr};
  GroupedLinear query{nullptr}, key{nullptr}, value{nullptr};
};

/// The parameter tensors (name, in, out) of a network of `shape`, in the order their values are
/// drawn: nn::Mlp's for the MLP and the set network (encoder first), then the attention's.
struct LayerSpec {
  std::string name;
  std::int64_t in, out;
};
std::vector<LayerSpec> layer_specs(const nn::MlpShape& shape);

}  // namespace spa::torch_nn
