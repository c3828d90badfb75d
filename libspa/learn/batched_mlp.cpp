#include "learn/batched_mlp.hpp"

#include <cmath>

#include "learn/fast_math.hpp"
#include "learn/small_gemm.hpp"

namespace spa {

namespace {

constexpr float kOne = 1.0f;

// reuses `t` when it already has the shape: the tapes are filled once per update
torch::Tensor& ensure(torch::Tensor& t, torch::IntArrayRef sizes, const torch::TensorOptions& o) {
  if (!t.defined() || t.sizes() != sizes) t = torch::empty(sizes, o);
  return t;
}

// forward(x): tanh through fast_math.hpp, as on the tape path; strided views, which the kernels
// do not handle, fall back to torch
void tanh_into(torch::Tensor& out, const torch::Tensor& in) {
  if (out.is_contiguous() && in.is_contiguous() && out.scalar_type() == torch::kFloat32 &&
      in.scalar_type() == torch::kFloat32 && out.numel() == in.numel())
    fast_tanh(in.data_ptr<float>(), out.data_ptr<float>(), in.numel());
  else
    at::tanh_out(out, in);
}

}  // namespace

BatchedMlpImpl::BatchedMlpImpl(BatchedMlpOptions options) : options_(std::move(options)) {
  reset();
}

void BatchedMlpImpl::reset() {
  const std::int64_t n = options_.num_agents();
  TORCH_CHECK(n >= 1 && options_.in_features() >= 1 && options_.out_features() >= 1,
              "BatchedMlp: agents, in and out features must be >= 1, got ", n, ", ",
              options_.in_features(), ", ", options_.out_features());
  std::vector<std::int64_t> widths = {options_.in_features()};
  for (auto h : options_.hidden()) widths.push_back(h);
  widths.push_back(options_.out_features());

  std::int64_t total = 0;
  for (std::size_t k = 0; k + 1 < widths.size(); ++k) total += n * (widths[k] + 1) * widths[k + 1];
  flat_ = torch::zeros({total}, torch::kFloat32);
  grad_flat_ = torch::zeros({total}, torch::kFloat32);

  weights_.clear();
  biases_.clear();
  weight_grads_.clear();
  bias_grads_.clear();
  segments_.clear();
  std::int64_t offset = 0;
  for (std::size_t k = 0; k + 1 < widths.size(); ++k) {
    const std::int64_t in = widths[k], out = widths[k + 1];
    auto view = [&](torch::Tensor& flat, std::int64_t at, std::int64_t rows) {
      return flat.narrow(0, at, n * rows * out).view({n, rows, out});
    };
    weights_.push_back(register_parameter("weight_" + std::to_string(k), view(flat_, offset, in),
                                          /*requires_grad=*/false));
    weight_grads_.push_back(view(grad_flat_, offset, in));
    segments_.push_back({offset, in * out});
    offset += n * in * out;
    biases_.push_back(register_parameter("bias_" + std::to_string(k), view(flat_, offset, 1),
                                         /*requires_grad=*/false));
    bias_grads_.push_back(view(grad_flat_, offset, 1));
    segments_.push_back({offset, out});
    offset += n * out;
  }
}

void BatchedMlpImpl::reset_parameters(Rng& rng) {
  const std::int64_t n = options_.num_agents();
  float* p = flat_.data_ptr<float>();
  for (std::int64_t a = 0; a < n; ++a) {
    for (std::int64_t k = 0; k < num_layers(); ++k) {
      const auto fan_in = weights_[k].size(1);
      const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
      const Segment& w = segments_[2 * k];
      const Segment& b = segments_[2 * k + 1];
      for (std::int64_t e = 0; e < w.per_agent; ++e)
        p[w.offset + a * w.per_agent + e] = static_cast<float>(rng.uniform(-bound, bound));
      for (std::int64_t e = 0; e < b.per_agent; ++e)
        p[b.offset + a * b.per_agent + e] = static_cast<float>(rng.uniform(-bound, bound));
    }
  }
}

torch::Tensor BatchedMlpImpl::forward(const torch::Tensor& x) {
  // x [n, rows, in] -> [n, rows, out]
  TORCH_CHECK(x.dim() == 3 && x.size(0) == options_.num_agents() &&
                  x.size(2) == options_.in_features(),
              "BatchedMlp::forward: expected [", options_.num_agents(), ", rows, ",
              options_.in_features(), "], got ", x.sizes());
  torch::Tensor h = x;
  for (std::int64_t k = 0; k < num_layers(); ++k) {
    h = torch::baddbmm(biases_[k], h, weights_[k]);
    if (k + 1 < num_layers() || options_.tanh_output()) tanh_into(h, h);
  }
  return h;
}

const torch::Tensor& BatchedMlpImpl::forward(const torch::Tensor& x, MlpTape& tape) {
  // x [n, rows, in] -> tape.act.back() [n, rows, out]; agent a's rows are one row-major block
  TORCH_CHECK(x.dim() == 3 && x.size(0) == options_.num_agents() &&
                  x.size(2) == options_.in_features() && x.is_contiguous() &&
                  x.scalar_type() == torch::kFloat32,
              "BatchedMlp::forward: expected contiguous float [", options_.num_agents(),
              ", rows, ", options_.in_features(), "], got ", x.sizes());
  const std::int64_t layers = num_layers(), n = x.size(0), rows = x.size(1);
  tape.act.resize(layers + 1);
  tape.act[0] = x;
  for (std::int64_t k = 0; k < layers; ++k) {
    const bool last = k + 1 == layers;
    const std::int64_t in = weights_[k].size(1), out = weights_[k].size(2);
    auto& y = ensure(tape.act[k + 1], {n, rows, out}, x.options());
    const bool squash_into_y = last && options_.tanh_output();
    float* z = squash_into_y ? ensure(tape.out_pre, y.sizes(), x.options()).data_ptr<float>()
                             : y.data_ptr<float>();
    const float* h = tape.act[k].data_ptr<float>();
    const float* w = weights_[k].data_ptr<float>();
    const float* bias = biases_[k].data_ptr<float>();
    // z_a = h_a W_a + b_a, agent by agent
    for (std::int64_t a = 0; a < n; ++a)
      small_gemm(rows, out, in, h + a * rows * in, in, 1, w + a * in * out, out, z + a * rows * out,
                 out, GemmInit::kBias, bias + a * out);
    if (squash_into_y) fast_tanh(z, y.data_ptr<float>(), n * rows * out);
    else if (!last) fast_tanh(z, z, n * rows * out);
  }
  return tape.act.back();
}

torch::Tensor BatchedMlpImpl::backward(MlpTape& tape, const torch::Tensor& grad_out,
                                       bool param_grads, bool input_grad, std::int64_t rows,
                                       bool grad_is_pre) {
  // grad_out [n, rows, out] -> dL/dx [n, rows, in]; parameter gradients into grad_flat()
  const std::int64_t layers = num_layers();
  TORCH_CHECK(static_cast<std::int64_t>(tape.act.size()) == layers + 1,
              "BatchedMlp::backward: the tape holds no forward pass");
  const std::int64_t n = options_.num_agents();
  // the forward pass ran on R rows per agent; the gradient covers the first `rows` of them
  const std::int64_t R = tape.act[0].size(1);
  if (rows < 0) rows = R;
  TORCH_CHECK(rows <= R && grad_out.dim() == 3 && grad_out.size(0) == n &&
                  grad_out.size(1) == rows && grad_out.size(2) == options_.out_features() &&
                  grad_out.is_contiguous() && grad_out.scalar_type() == torch::kFloat32,
              "BatchedMlp::backward: expected contiguous float grad_out [", n, ", ", rows, ", ",
              options_.out_features(), "], got ", grad_out.sizes());
  tape.grad_pre.resize(layers);
  tape.grad_in.resize(layers);
  const float* g = grad_out.data_ptr<float>();  // dL/d(output of layer k) [n, rows, out]
  for (std::int64_t k = layers - 1; k >= 0; --k) {
    const bool last = k + 1 == layers;
    const bool has_tanh = !last || options_.tanh_output();
    const std::int64_t in = weights_[k].size(1), out = weights_[k].size(2);
    const float* g_pre = g;  // dL/d(pre-activation of layer k)
    if (has_tanh && !(last && grad_is_pre)) {
      // d tanh(z)/dz = 1 - tanh(z)^2, from the kept output
      float* gp = ensure(tape.grad_pre[k], {n, rows, out}, grad_out.options()).data_ptr<float>();
      const float* y = tape.act[k + 1].data_ptr<float>();
      for (std::int64_t a = 0; a < n; ++a)
        fast_tanh_backward(g + a * rows * out, y + a * R * out, gp + a * rows * out, rows * out);
      g_pre = gp;
    }
    const float* h = tape.act[k].data_ptr<float>();  // the layer's input [n, R, in]
    if (param_grads) {
      float* dw = weight_grads_[k].data_ptr<float>();
      float* db = bias_grads_[k].data_ptr<float>();
      for (std::int64_t a = 0; a < n; ++a) {
        // dW_a = h_a^T g_a [in, out]; db_a = sum over rows of g_a
        const float* ga = g_pre + a * rows * out;
        small_gemm(in, out, rows, h + a * R * in, 1, in, ga, out, dw + a * in * out, out,
                   GemmInit::kZero);
        // the sum as a product with a row of ones (a_row = a_col = 0: A(0, k) = 1)
        small_gemm(1, out, rows, &kOne, 0, 0, ga, out, db + a * out, out, GemmInit::kZero);
      }
    }
    if (k == 0 && !input_grad) return {};
    // dx_a = g_a W_a^T [rows, in], from W_a^T laid out row-major for the kernel
    auto& g_in = ensure(tape.grad_in[k], {n, rows, in}, grad_out.options());
    float* gi = g_in.data_ptr<float>();
    const float* w = weights_[k].data_ptr<float>();
    tape.weight_t.resize(static_cast<std::size_t>(in * out));
    for (std::int64_t a = 0; a < n; ++a) {
      transpose_matrix(in, out, w + a * in * out, tape.weight_t.data());
      small_gemm(rows, in, out, g_pre + a * rows * out, out, 1, tape.weight_t.data(), in,
                 gi + a * rows * in, in, GemmInit::kZero);
    }
    g = gi;
  }
  return tape.grad_in[0];
}

BatchedMlp copy_of(const BatchedMlp& net) {
  BatchedMlp copy(net->options());
  torch::NoGradGuard no_grad;
  copy->flat().copy_(net->flat());
  return copy;
}

torch::nn::Sequential unbatched_agent(const BatchedMlp& net, std::int64_t agent) {
  torch::NoGradGuard no_grad;
  torch::nn::Sequential seq;
  for (std::int64_t k = 0; k < net->num_layers(); ++k) {
    const auto& w = net->weight(k);
    torch::nn::Linear linear(w.size(1), w.size(2));
    linear->weight.copy_(w[agent].t());
    linear->bias.copy_(net->bias(k)[agent].view({-1}));
    seq->push_back(linear);
    if (k + 1 < net->num_layers() || net->options().tanh_output()) seq->push_back(torch::nn::Tanh());
  }
  return seq;
}

}  // namespace spa
