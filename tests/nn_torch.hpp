#pragma once
// The tests' bridge between libspa/nn and LibTorch: torch views of a network's named tensors (they
// share the memory, so writing through them sets the network), Tensor3 <-> torch copies, and a
// group of an nn::Mlp as a torch::nn::Sequential, the reference the layers are checked against.

#include <torch/torch.h>

#include <cstdint>
#include <string>

#include "spa/nn/mlp.hpp"
#include "spa/nn/network.hpp"

namespace spa::test {

inline torch::Tensor values(nn::Network& net) {
  return torch::from_blob(net.params().values(), {net.params().size()});
}
inline torch::Tensor grads(nn::Network& net) {
  return torch::from_blob(net.params().grads(), {net.params().size()});
}
/// Tensor `name` of `data` (the values, or an array laid out like them) as [groups, rows, cols].
inline torch::Tensor tensor_view(const nn::Parameters& p, const std::string& name, const float* data) {
  const auto& t = p.tensor(name);
  return torch::from_blob(const_cast<float*>(data) + t.offset, {p.groups(), t.rows, t.cols});
}
/// Layer k's weight [groups, in, out] and bias [groups, 1, out], views of the values.
inline torch::Tensor weight(nn::Network& net, int k) {
  return tensor_view(net.params(), "layer" + std::to_string(k) + ".weight", net.params().values());
}
inline torch::Tensor bias(nn::Network& net, int k) {
  return tensor_view(net.params(), "layer" + std::to_string(k) + ".bias", net.params().values());
}

inline nn::Tensor3 to_tensor3(const torch::Tensor& x) {
  auto c = x.contiguous().to(torch::kFloat32);
  nn::Tensor3 out(c.size(0), c.size(1), c.size(2));
  std::copy_n(c.data_ptr<float>(), out.size(), out.data.data());
  return out;
}
inline torch::Tensor to_torch(const nn::Tensor3& x) {
  return torch::from_blob(const_cast<float*>(x.data.data()), {x.groups, x.rows, x.cols}).clone();
}

/// Group `g` of `net` as Linear and Tanh layers (the output Tanh only when `output_tanh` and the
/// network has one), with copies of its parameters.
inline torch::nn::Sequential unbatched_agent(nn::Network& net, std::int64_t g, bool output_tanh = true) {
  torch::NoGradGuard no_grad;
  torch::nn::Sequential seq;
  for (int k = 0; k < net.num_layers(); ++k) {
    const auto w = weight(net, k)[g];
    torch::nn::Linear linear(w.size(0), w.size(1));
    linear->weight.copy_(w.t());
    linear->bias.copy_(bias(net, k)[g].view({-1}));
    seq->push_back(linear);
    if (k + 1 < net.num_layers() || (output_tanh && net.shape().tanh_output))
      seq->push_back(torch::nn::Tanh());
  }
  return seq;
}

/// Group g's share of `data` (laid out like net's values) in the order of unbatched_agent's
/// parameters(): per layer W^T flattened, then b.
inline torch::Tensor agent_flat(nn::Network& net, const float* data, std::int64_t g) {
  std::vector<torch::Tensor> parts;
  for (int k = 0; k < net.num_layers(); ++k) {
    const std::string layer = "layer" + std::to_string(k);
    parts.push_back(tensor_view(net.params(), layer + ".weight", data)[g].t().flatten());
    parts.push_back(tensor_view(net.params(), layer + ".bias", data)[g].flatten());
  }
  return torch::cat(parts);
}

/// Group g of the layers `prefix`layer0 .. layer<count - 1> of `net` as Linear and Tanh layers,
/// a Tanh after each but the last, and after the last when `tanh_last` (a set input's encoder
/// is "encoder.", the MLP proper "").
inline torch::nn::Sequential unbatched_stack(nn::Network& net, std::int64_t g, const std::string& prefix,
                                             int count, bool tanh_last) {
  torch::NoGradGuard no_grad;
  torch::nn::Sequential seq;
  for (int k = 0; k < count; ++k) {
    const std::string layer = prefix + "layer" + std::to_string(k);
    const auto w = tensor_view(net.params(), layer + ".weight", net.params().values())[g];
    torch::nn::Linear linear(w.size(0), w.size(1));
    linear->weight.copy_(w.t());
    linear->bias.copy_(tensor_view(net.params(), layer + ".bias", net.params().values())[g].view({-1}));
    seq->push_back(linear);
    if (k + 1 < count || tanh_last) seq->push_back(torch::nn::Tanh());
  }
  return seq;
}

/// Group g's share of `data` (laid out like net's values) for every tensor in registration
/// order (a set input's encoder first): each weight transposed and flattened, each bias
/// flattened, as the torch modules' parameters() list them.
inline torch::Tensor all_flat(nn::Network& net, const float* data, std::int64_t g) {
  std::vector<torch::Tensor> parts;
  for (const auto& t : net.params().tensors()) {
    const auto v = tensor_view(net.params(), t.name, data)[g];
    const bool weight = t.name.size() > 7 && t.name.compare(t.name.size() - 7, 7, ".weight") == 0;
    parts.push_back(weight ? v.t().flatten() : v.flatten());
  }
  return torch::cat(parts);
}

}  // namespace spa::test
