#pragma once
// Elementwise kernels faster than LibTorch's own on our sizes. torch::tanh goes through SLEEF's
// 1-ULP tanh and was the largest single cost of an update; a rational approximation vectorised
// for AVX2 costs a fraction of it (docs/performance.md: the update's profile). The AVX-512
// or AVX2 build is chosen at run time, so the binary still runs on any x86-64 CPU. No torch in
// this header.

#include <cstdint>

namespace spa {

/// y[i] = tanh(x[i]) for i < n (x == y allowed); |error| < 1e-6.
void fast_tanh(const float* x, float* y, std::int64_t n);

/// out[i] = grad[i] * (1 - y[i]^2) for i < n (out may alias grad).
void fast_tanh_backward(const float* grad, const float* y, float* out, std::int64_t n);

}  // namespace spa
