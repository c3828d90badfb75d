#pragma once
// The loops behind fast_math.hpp. Included by fast_math.cpp (baseline x86-64) and fast_math_isa.cpp,
// built once with -mavx2 -mfma and once with -mavx512f: the anonymous namespace gives each
// translation unit its own copy, so the linker never merges a vector build into the baseline one
// (which a shared inline or template function would allow).
//
// The three builds give the same bits: every fused multiply-add is written as exact_fma (the
// instruction where the build has FMA, an exact emulation in the baseline build), and these
// files are compiled with -ffp-contract=off, so the compiler fuses nothing else. The fmas are
// where GCC's default contraction had put them in the AVX2 build, whose outputs therefore did
// not change.

#include <cmath>
#include <cstdint>

#include "spa/nn/exact_fma.hpp"

namespace spa {
namespace {

/// y = tanh(x): a rational approximation, odd degree-13 over even degree-6 polynomial, with the
/// coefficients of Eigen's generic_fast_tanh_float, for |x| <= 7.9053; |error| < 1e-6 (tested).
/// Plain loops that the compiler vectorises for whatever instruction set the translation unit
/// targets. The same outputs, bit for bit over all 2^32 inputs, as the AVX2 build of the
/// earlier form (inputs clamped to 7.9053, the ratio clamped to [-1, 1], fmas where GCC chose),
/// whose clamps never changed a result: the division, not the selects, bounds its speed.
void tanh_kernel(const float* x, float* y, std::int64_t n) {
  constexpr float kClamp = 7.90531110763549805f;
  for (std::int64_t i = 0; i < n; ++i) {
    const float a = x[i];
    const float x2 = a * a;
    // Horner's rule, one fma per step
    float p = exact_fma(x2, -2.76076847742355e-16f, 2.00018790482477e-13f);
    p = exact_fma(x2, p, -8.60467152213735e-11f);
    p = exact_fma(x2, p, 5.12229709037114e-08f);
    p = exact_fma(x2, p, 1.48572235717979e-05f);
    p = exact_fma(x2, p, 6.37261928875436e-04f);
    p = exact_fma(x2, p, 4.89352455891786e-03f);
    p = a * p;
    float q = exact_fma(x2, 1.19825839466702e-06f, 1.18534705686654e-04f);
    q = exact_fma(x2, q, 2.26843463243900e-03f);
    q = exact_fma(x2, q, 4.89352518554385e-03f);
    // inside the clamp the ratio never leaves [-1, 1] (checked for every float); past it tanh
    // is +-1 to float precision (and the polynomials may overflow); tiny inputs: tanh(x) = x
    const float r = p / q;
    const float mag = std::fabs(a);
    y[i] = mag > kClamp ? std::copysign(1.0f, a) : mag < 0.0004f ? a : r;
  }
}

/// out = grad * (1 - y^2), the derivative of tanh from its output y; 1 - y^2 as one fma.
void tanh_backward_kernel(const float* grad, const float* y, float* out, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) out[i] = grad[i] * exact_fma(-y[i], y[i], 1.0f);
}

}  // namespace
}  // namespace spa
