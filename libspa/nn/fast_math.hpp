#pragma once
// Elementwise kernels faster than LibTorch's own on our sizes. torch::tanh goes through SLEEF's
// 1-ULP tanh and was the largest single cost of an update; a rational approximation vectorised
// for AVX2 costs a fraction of it (docs/performance.md: the update's profile). The AVX-512, AVX2
// or baseline build is chosen at run time (cpu_isa.hpp), so the binary still runs on any x86-64
// CPU, and all three give the same bits (fast_tanh_kernel.hpp says how). No torch in this header.

#include <cstdint>

namespace spa {

/// y[i] = tanh(x[i]) for i < n (x == y allowed); |error| < 1e-6.
void fast_tanh(const float* x, float* y, std::int64_t n);

/// out[i] = grad[i] * (1 - y[i]^2) for i < n (out may alias grad).
void fast_tanh_backward(const float* grad, const float* y, float* out, std::int64_t n);

/// The builds themselves, for the tests that compare them; call one only when the CPU has its
/// instructions (cpu_has in cpu_isa.hpp).
namespace detail {
void fast_tanh_avx512(const float* x, float* y, std::int64_t n);
void fast_tanh_backward_avx512(const float* grad, const float* y, float* out, std::int64_t n);
void fast_tanh_avx2(const float* x, float* y, std::int64_t n);
void fast_tanh_backward_avx2(const float* grad, const float* y, float* out, std::int64_t n);
void fast_tanh_baseline(const float* x, float* y, std::int64_t n);
void fast_tanh_backward_baseline(const float* grad, const float* y, float* out, std::int64_t n);
}  // namespace detail

}  // namespace spa
