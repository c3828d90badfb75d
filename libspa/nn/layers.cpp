#include "spa/nn/layers.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "spa/nn/fast_math.hpp"
#include "spa/nn/small_gemm.hpp"

namespace spa::nn {

namespace {

constexpr float kOne = 1.0f;

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

Dense::Dense(Parameters& params, const std::string& name, std::int64_t in, std::int64_t out)
    : in_(in), out_(out), weight_(params.add(name + ".weight", in, out)),
      bias_(params.add(name + ".bias", 1, out)) {}

void Dense::init_group(Parameters& params, std::int64_t g, Rng& rng) const {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_));
  float* w = params.value(weight_, g);
  for (std::int64_t e = 0; e < in_ * out_; ++e) w[e] = static_cast<float>(rng.uniform(-bound, bound));
  float* b = params.value(bias_, g);
  for (std::int64_t e = 0; e < out_; ++e) b[e] = static_cast<float>(rng.uniform(-bound, bound));
}

void Dense::forward(const Parameters& params, const Tensor3& x, Tensor3& z) const {
  const bool shared = params.groups() == 1;
  require(x.cols == in_ && (shared || x.groups == params.groups()),
          "Dense::forward: input shape mismatch");
  z.resize(x.groups, x.rows, out_);
  // one network for every group: its groups' rows are one contiguous matrix
  if (shared) {
    small_gemm(x.groups * x.rows, out_, in_, x.data.data(), in_, 1, params.value(weight_, 0), out_,
               z.data.data(), out_, GemmInit::kBias, params.value(bias_, 0));
    return;
  }
  for (std::int64_t g = 0; g < x.groups; ++g)
    small_gemm(x.rows, out_, in_, x.group(g), in_, 1, params.value(weight_, g), out_, z.group(g),
               out_, GemmInit::kBias, params.value(bias_, g));
}

void Dense::backward(Parameters& params, const Tensor3& x, const Tensor3& g_z, bool param_grads,
                     Tensor3* g_x, std::vector<float>& scratch) const {
  const std::int64_t rows = g_z.rows, R = x.rows;
  const bool shared = params.groups() == 1;
  require(g_z.groups == x.groups && g_z.cols == out_ && rows <= R,
          "Dense::backward: gradient shape mismatch");
  auto pg = [&](std::int64_t g) { return shared ? 0 : g; };
  if (param_grads) {
    for (std::int64_t g = 0; g < x.groups; ++g) {
      // dW = x^T g_z [in, out] over the first `rows` rows; db = the column sums of g_z, as a
      // product with a row of ones (a_row = a_col = 0: A(0, k) = 1). A shared network sums
      // over the groups: each group continues the previous one's FMA chain (kAccumulate)
      const GemmInit init = shared && g > 0 ? GemmInit::kAccumulate : GemmInit::kZero;
      small_gemm(in_, out_, rows, x.group(g), 1, in_, g_z.group(g), out_, params.grad(weight_, pg(g)),
                 out_, init);
      small_gemm(1, out_, rows, &kOne, 0, 0, g_z.group(g), out_, params.grad(bias_, pg(g)), out_,
                 init);
    }
  }
  if (!g_x) return;
  // dx = g_z W^T [rows, in], from W^T laid out row-major for the kernel
  g_x->resize(x.groups, rows, in_);
  scratch.resize(static_cast<std::size_t>(in_ * out_));
  for (std::int64_t g = 0; g < x.groups; ++g) {
    if (!shared || g == 0) transpose_matrix(in_, out_, params.value(weight_, pg(g)), scratch.data());
    small_gemm(rows, in_, out_, g_z.group(g), out_, 1, scratch.data(), in_, g_x->group(g), in_,
               GemmInit::kZero);
  }
}

void Tanh::forward(const Tensor3& z, Tensor3& y) {
  if (&y != &z) y.resize(z.groups, z.rows, z.cols);
  fast_tanh(z.data.data(), y.data.data(), z.size());
}

void Tanh::backward(const Tensor3& g_y, const Tensor3& y, Tensor3& g_z) {
  require(g_y.groups == y.groups && g_y.cols == y.cols && g_y.rows <= y.rows,
          "Tanh::backward: gradient shape mismatch");
  if (&g_z != &g_y) g_z.resize(g_y.groups, g_y.rows, g_y.cols);
  const std::int64_t block = g_y.rows * g_y.cols;
  for (std::int64_t g = 0; g < g_y.groups; ++g)
    fast_tanh_backward(g_y.group(g), y.group(g), g_z.group(g), block);
}

MeanPool::MeanPool(std::int64_t set_size) : k_(set_size) {
  if (k_ < 1)
    throw std::invalid_argument("MeanPool: set_size " + std::to_string(k_) + ", expected >= 1");
}

void MeanPool::forward(const Tensor3& x, const Tensor3* mask, Tensor3& y) const {
  require(x.rows % k_ == 0, "MeanPool::forward: rows are not a multiple of the set size");
  require(!mask || (mask->groups == x.groups && mask->rows * mask->cols == x.rows),
          "MeanPool::forward: mask shape mismatch");
  const std::int64_t R = x.rows / k_, C = x.cols;
  y.resize(x.groups, R, C);
  for (std::int64_t g = 0; g < x.groups; ++g) {
    for (std::int64_t r = 0; r < R; ++r) {
      float* out = y.row(g, r);
      std::fill(out, out + C, 0.0f);
      float count = 0.0f;
      for (std::int64_t j = 0; j < k_; ++j) {
        const float m = mask ? mask->group(g)[r * k_ + j] : 1.0f;
        if (m == 0.0f) continue;
        count += m;
        const float* in = x.row(g, r * k_ + j);
        for (std::int64_t c = 0; c < C; ++c) out[c] += m * in[c];
      }
      const float inv = 1.0f / std::max(count, 1.0f);
      for (std::int64_t c = 0; c < C; ++c) out[c] *= inv;
    }
  }
}

void MeanPool::backward(const Tensor3& g_y, const Tensor3* mask, Tensor3& g_x) const {
  const std::int64_t R = g_y.rows, C = g_y.cols;
  // the mask of the forward pass; the backward may cover only its first R rows of each group
  require(!mask || (mask->groups == g_y.groups && mask->rows * mask->cols >= R * k_),
          "MeanPool::backward: mask shape mismatch");
  g_x.resize(g_y.groups, R * k_, C);
  for (std::int64_t g = 0; g < g_y.groups; ++g) {
    for (std::int64_t r = 0; r < R; ++r) {
      float count = 0.0f;
      for (std::int64_t j = 0; j < k_; ++j) count += mask ? mask->group(g)[r * k_ + j] : 1.0f;
      const float inv = 1.0f / std::max(count, 1.0f);
      for (std::int64_t j = 0; j < k_; ++j) {
        const float m = (mask ? mask->group(g)[r * k_ + j] : 1.0f) * inv;
        const float* gy = g_y.row(g, r);
        float* gx = g_x.row(g, r * k_ + j);
        for (std::int64_t c = 0; c < C; ++c) gx[c] = m * gy[c];
      }
    }
  }
}

void Concat::forward(const std::vector<const Tensor3*>& parts, Tensor3& y) {
  require(!parts.empty(), "Concat::forward: no parts");
  std::int64_t cols = 0;
  for (const Tensor3* p : parts) {
    require(p->groups == parts[0]->groups && p->rows == parts[0]->rows,
            "Concat::forward: the parts' groups or rows differ");
    cols += p->cols;
  }
  y.resize(parts[0]->groups, parts[0]->rows, cols);
  for (std::int64_t g = 0; g < y.groups; ++g)
    for (std::int64_t r = 0; r < y.rows; ++r) {
      float* out = y.row(g, r);
      for (const Tensor3* p : parts) {
        std::memcpy(out, p->row(g, r), static_cast<std::size_t>(p->cols) * sizeof(float));
        out += p->cols;
      }
    }
}

void Concat::backward(const Tensor3& g_y, std::int64_t begin, std::int64_t count, Tensor3& g_x) {
  require(begin >= 0 && count >= 1 && begin + count <= g_y.cols,
          "Concat::backward: columns out of range");
  g_x.resize(g_y.groups, g_y.rows, count);
  for (std::int64_t g = 0; g < g_y.groups; ++g)
    for (std::int64_t r = 0; r < g_y.rows; ++r)
      std::memcpy(g_x.row(g, r), g_y.row(g, r) + begin,
                  static_cast<std::size_t>(count) * sizeof(float));
}

}  // namespace spa::nn
