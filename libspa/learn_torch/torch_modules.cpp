#include "spa/learn_torch/torch_modules.hpp"

#include <cmath>
#include <stdexcept>

#include "spa/nn/fast_math.hpp"

namespace spa::torch_nn {

namespace {

struct FastTanh : torch::autograd::Function<FastTanh> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x) {
    const torch::Tensor in = x.contiguous();
    torch::Tensor y = torch::empty_like(in);
    fast_tanh(in.data_ptr<float>(), y.data_ptr<float>(), in.numel());
    ctx->save_for_backward({y});
    return y;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const torch::Tensor y = ctx->get_saved_variables()[0];
    const torch::Tensor g = grads[0].contiguous();
    torch::Tensor out = torch::empty_like(y);
    fast_tanh_backward(g.data_ptr<float>(), y.data_ptr<float>(), out.data_ptr<float>(), y.numel());
    return {out};
  }
};

}  // namespace

torch::Tensor tanh(const torch::Tensor& x) { return FastTanh::apply(x); }

torch::Tensor view_of(const nn::Parameters& params, const std::string& name, const float* data) {
  const nn::ParamTensor& t = params.tensor(name);
  return torch::from_blob(const_cast<float*>(data) + t.offset, {params.groups(), t.rows, t.cols});
}

GroupedLinearImpl::GroupedLinearImpl(nn::Parameters& params, const std::string& prefix) {
  weight = register_parameter("weight", view_of(params, prefix + ".weight", params.values()));
  bias = register_parameter("bias", view_of(params, prefix + ".bias", params.values()));
}

torch::Tensor GroupedLinearImpl::forward(const torch::Tensor& x) {
  const std::int64_t G = x.size(0), R = x.size(1), groups = weight.size(0);
  // a shared layer (one group) reads all groups' rows as one batch
  const torch::Tensor rows = groups == G ? x : x.reshape({groups, G / groups * R, x.size(2)});
  return torch::baddbmm(bias, rows, weight).view({G, R, weight.size(2)});
}

TanhStackImpl::TanhStackImpl(nn::Parameters& params, const std::string& prefix, std::int64_t count,
                             bool tanh_last_)
    : tanh_last(tanh_last_) {
  for (std::int64_t k = 0; k < count; ++k) {
    const std::string name = "layer" + std::to_string(k);
    layers.push_back(register_module(name, GroupedLinear(params, prefix + name)));
  }
}

torch::Tensor TanhStackImpl::forward(torch::Tensor x) {
  for (std::size_t k = 0; k < layers.size(); ++k) {
    x = layers[k]->forward(x);
    if (k + 1 < layers.size() || tanh_last) x = torch_nn::tanh(x);
  }
  return x;
}

namespace {

std::int64_t mlp_layers(const nn::MlpShape& s) { return static_cast<std::int64_t>(s.hidden.size()) + 1; }
std::int64_t encoder_layers(const nn::MlpShape& s) { return static_cast<std::int64_t>(s.set.encoder.size()); }

// the MLP proper's layers are the module's own children (layer<k>), as their names have no prefix
TanhStack own_layers(torch::nn::Module& m, nn::Parameters& params, const nn::MlpShape& s) {
  TanhStack stack(params, "", mlp_layers(s), false);
  for (std::size_t k = 0; k < stack->layers.size(); ++k)
    m.register_module("layer" + std::to_string(k), stack->layers[k]);
  return stack;
}

}  // namespace

MlpNet::MlpNet(nn::Parameters& params, const nn::MlpShape& shape) { mlp = own_layers(*this, params, shape); }

torch::Tensor MlpNet::forward(const torch::Tensor& x) { return mlp->forward(x); }

SplitSet split_set(const torch::Tensor& x, const nn::MlpShape& s) {
  const std::int64_t G = x.size(0), R = x.size(1), K = s.set.members, M = s.set.member_in;
  const std::int64_t own = s.in - K * M;
  SplitSet out;
  out.own = x.narrow(2, 0, own);
  out.records = x.narrow(2, own, K * M).reshape({G, R * K, M});
  out.mask = s.set.presence < 0
                 ? torch::ones({G, R, K, 1}, x.options())
                 : out.records.select(2, s.set.presence).detach().reshape({G, R, K, 1});
  return out;
}

SetNet::SetNet(nn::Parameters& params, const nn::MlpShape& s) : shape(s) {
  encoder = register_module("encoder", TanhStack(params, "encoder.", encoder_layers(s), true));
  mlp = own_layers(*this, params, s);
}

torch::Tensor SetNet::forward(const torch::Tensor& x) {
  const SplitSet set = split_set(x, shape);
  const std::int64_t G = x.size(0), R = x.size(1), K = shape.set.members;
  const torch::Tensor encoded = encoder->forward(set.records).view({G, R, K, -1});
  // the mean over the records present (none present: zero)
  const torch::Tensor count = set.mask.sum(2).clamp_min(1.0);
  const torch::Tensor pooled = (encoded * set.mask).sum(2) / count;
  return mlp->forward(torch::cat({set.own, pooled}, 2));
}

AttentionNet::AttentionNet(nn::Parameters& params, const nn::MlpShape& s) : shape(s) {
  encoder = register_module("encoder", TanhStack(params, "encoder.", encoder_layers(s), true));
  own_encoder = register_module("own_encoder", TanhStack(params, "own_encoder.", encoder_layers(s), true));
  auto attention = register_module("attention", std::make_shared<torch::nn::Module>());
  query = attention->register_module("query", GroupedLinear(params, "attention.query"));
  key = attention->register_module("key", GroupedLinear(params, "attention.key"));
  value = attention->register_module("value", GroupedLinear(params, "attention.value"));
  mlp = own_layers(*this, params, s);
}

torch::Tensor AttentionNet::forward(const torch::Tensor& x) {
  const SplitSet set = split_set(x, shape);
  const std::int64_t G = x.size(0), R = x.size(1), K = shape.set.members, H = shape.set.heads;
  const std::int64_t E = shape.set.encoder.back(), d = E / H;
  const torch::Tensor e = encoder->forward(set.records);                   // [G, R K, E]
  const torch::Tensor q = query->forward(own_encoder->forward(set.own))    // [G, R, 1, H, d]
                              .view({G, R, 1, H, d});
  const torch::Tensor k = key->forward(e).view({G, R, K, H, d});
  const torch::Tensor v = torch_nn::tanh(value->forward(e)).view({G, R, K, H, d});
  const torch::Tensor present = set.mask > 0.5;                             // [G, R, K, 1]
  const torch::Tensor scores = ((q * k).sum(4) / std::sqrt(static_cast<double>(d)))
                                   .masked_fill(present.logical_not(), -1e9);  // [G, R, K, H]
  // absent records weigh nothing, and a row with none present sums to zero
  const torch::Tensor weights = torch::softmax(scores, 2) * set.mask;
  const torch::Tensor summary = (weights.unsqueeze(4) * v).sum(2).reshape({G, R, E});
  return mlp->forward(torch::cat({set.own, summary}, 2));
}

std::vector<LayerSpec> layer_specs(const nn::MlpShape& s) {
  std::vector<LayerSpec> specs;
  auto stack = [&](const std::string& prefix, std::int64_t in, const std::vector<std::int64_t>& widths) {
    for (std::size_t k = 0; k < widths.size(); ++k) {
      specs.push_back({prefix + "layer" + std::to_string(k), in, widths[k]});
      in = widths[k];
    }
  };
  std::vector<std::int64_t> widths = s.hidden;
  widths.push_back(s.out);
  if (s.set.members == 0) {
    stack("", s.in, widths);
    return specs;
  }
  const std::int64_t own = s.in - s.set.members * s.set.member_in, E = s.set.encoder.back();
  stack("encoder.", s.set.member_in, s.set.encoder);
  if (s.set.heads > 0) {
    stack("own_encoder.", own, s.set.encoder);
    for (const char* name : {"attention.query", "attention.key", "attention.value"}) specs.push_back({name, E, E});
  }
  stack("", own + E, widths);
  return specs;
}

}  // namespace spa::torch_nn
