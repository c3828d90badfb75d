#include "nn/mlp.hpp"

#include <stdexcept>
#include <string>

namespace spa::nn {

namespace {

std::vector<Dense> build(const MlpShape& s, Parameters& params) {
  if (s.groups < 1 || s.in < 1 || s.out < 1)
    throw std::invalid_argument("Mlp: groups, in and out must be >= 1, got " +
                                std::to_string(s.groups) + ", " + std::to_string(s.in) + ", " +
                                std::to_string(s.out));
  std::vector<std::int64_t> widths = {s.in};
  widths.insert(widths.end(), s.hidden.begin(), s.hidden.end());
  widths.push_back(s.out);
  std::vector<Dense> layers;
  for (std::size_t k = 0; k + 1 < widths.size(); ++k)
    layers.emplace_back(params, "layer" + std::to_string(k), widths[k], widths[k + 1]);
  return layers;
}

}  // namespace

Mlp::Mlp(MlpShape shape) : shape_(std::move(shape)), params_(shape_.groups) {
  layers_ = build(shape_, params_);
}

void Mlp::reset_parameters(Rng& rng) {
  for (std::int64_t g = 0; g < shape_.groups; ++g)
    for (const Dense& layer : layers_) layer.init_group(params_, g, rng);
}

const Tensor3& Mlp::forward(const Tensor3& x, MlpTape& tape) const {
  if (x.groups != shape_.groups || x.cols != shape_.in)
    throw std::invalid_argument("Mlp::forward: expected [" + std::to_string(shape_.groups) +
                                ", rows, " + std::to_string(shape_.in) + "], got [" +
                                std::to_string(x.groups) + ", " + std::to_string(x.rows) + ", " +
                                std::to_string(x.cols) + "]");
  const std::int64_t L = num_layers();
  tape.input = &x;
  tape.out.resize(L);
  for (std::int64_t k = 0; k < L; ++k) {
    const Tensor3& h = k == 0 ? x : tape.out[k - 1];
    const bool last = k + 1 == L;
    if (last && shape_.tanh_output) {
      layers_[k].forward(params_, h, tape.out_pre);
      Tanh::forward(tape.out_pre, tape.out[k]);
    } else {
      layers_[k].forward(params_, h, tape.out[k]);
      if (!last) Tanh::forward(tape.out[k], tape.out[k]);
    }
  }
  return tape.out.back();
}

const Tensor3* Mlp::backward(MlpTape& tape, const Tensor3& grad_out, bool param_grads,
                             bool input_grad, bool grad_is_pre) {
  const std::int64_t L = num_layers();
  if (!tape.input || static_cast<std::int64_t>(tape.out.size()) != L)
    throw std::invalid_argument("Mlp::backward: the tape holds no forward pass");
  tape.grad_pre.resize(L);
  tape.grad_in.resize(L);
  const Tensor3* g = &grad_out;  // dL/d(output of layer k)
  for (std::int64_t k = L - 1; k >= 0; --k) {
    const bool last = k + 1 == L;
    const bool has_tanh = !last || shape_.tanh_output;
    if (has_tanh && !(last && grad_is_pre)) {
      Tanh::backward(*g, tape.out[k], tape.grad_pre[k]);
      g = &tape.grad_pre[k];
    }
    const Tensor3& h = k == 0 ? *tape.input : tape.out[k - 1];
    Tensor3* g_in = k == 0 && !input_grad ? nullptr : &tape.grad_in[k];
    layers_[k].backward(params_, h, *g, param_grads, g_in, tape.scratch);
    if (!g_in) return nullptr;
    g = g_in;
  }
  return g;
}

}  // namespace spa::nn
