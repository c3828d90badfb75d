#pragma once
// The loops behind fast_math.hpp. Included by fast_math.cpp (baseline x86-64) and
// fast_math_avx2.cpp (compiled with -mavx2 -mfma): the anonymous namespace gives each
// translation unit its own copy, so the linker never merges the AVX2 build into the baseline
// one (which a shared inline or template function would allow).

#include <cstdint>

namespace spa {
namespace {

/// y = tanh(x): a rational approximation, odd degree-13 over even degree-6 polynomial, with the
/// coefficients of Eigen's generic_fast_tanh_float; |error| < 1e-6 (tested). Plain loops that
/// the compiler vectorises for whatever instruction set the translation unit targets.
void tanh_kernel(const float* x, float* y, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) {
    const float a = x[i];
    const float c = a > 7.90531110763549805f ? 7.90531110763549805f
                                             : (a < -7.90531110763549805f ? -7.90531110763549805f : a);
    const float x2 = c * c;
    float p = x2 * -2.76076847742355e-16f + 2.00018790482477e-13f;
    p = x2 * p + -8.60467152213735e-11f;
    p = x2 * p + 5.12229709037114e-08f;
    p = x2 * p + 1.48572235717979e-05f;
    p = x2 * p + 6.37261928875436e-04f;
    p = x2 * p + 4.89352455891786e-03f;
    p = c * p;
    float q = x2 * 1.19825839466702e-06f + 1.18534705686654e-04f;
    q = x2 * q + 2.26843463243900e-03f;
    q = x2 * q + 4.89352518554385e-03f;
    float r = p / q;
    // the approximation may round a hair past +-1; a tanh output never leaves [-1, 1]
    r = r > 1.0f ? 1.0f : (r < -1.0f ? -1.0f : r);
    // tiny inputs: tanh(x) = x to float precision
    y[i] = (a < 0.0004f && a > -0.0004f) ? a : r;
  }
}

/// out = grad * (1 - y^2), the derivative of tanh from its output y.
void tanh_backward_kernel(const float* grad, const float* y, float* out, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) out[i] = grad[i] * (1.0f - y[i] * y[i]);
}

}  // namespace
}  // namespace spa
