#pragma once
// fma(a, b, c) of floats, rounded once, as the FMA instruction computes it, in every build of the
// kernels: the instruction where the translation unit targets one (x86 with -mfma; every AArch64
// CPU, where fmadd and the vector fmla are base instructions), else an emulation from doubles
// that SSE2 vectorises, where glibc's fmaf is a call per element (30x slower in the tanh
// kernel). The anonymous namespace gives each translation unit its own copy, so the linker never
// merges the bodies.
//
// The emulation: a b is exact in a double (24 + 24 bits); s = a b + c rounded to a double, and
// e = (a b + c) - s exactly (Knuth's two-sum). Where s is inexact its lowest bit is made odd,
// toward e (rounding to odd); rounded to a float from there the result is the correctly rounded
// fma (53 >= 2 x 24 + 2 bits: Boldo and Melquiond, IEEE Trans. Computers 57(4), 2008).
// Checked against the instruction (or glibc's fmaf) bit for bit: tests/fast_math_test.cpp.

#include <cmath>
#include <cstdint>
#include <cstring>

namespace spa {
namespace {

inline float exact_fma_emulated(float a, float b, float c) {
  const double p = static_cast<double>(a) * b, cd = c;
  const double s = p + cd;
  const double v = s - p;
  const double e = (p - (s - v)) + (cd - v);
  std::uint64_t bits, e_bits;
  std::memcpy(&bits, &s, sizeof bits);
  std::memcpy(&e_bits, &e, sizeof e_bits);
  // where s is inexact (e not 0, and not NaN as past infinity) and its last bit even, one step
  // toward e: up in magnitude where e has s's sign, down where not. Shifts and masks only, as
  // SSE2 has no 64-bit compare and the loops must still vectorise
  const std::uint64_t e_mag = e_bits << 1;
  const std::uint64_t inexact = (e_mag | (0 - e_mag)) >> 63;
  const std::uint64_t e_finite = 1 - ((((e_bits >> 52) & 0x7FF) + 1) >> 11);
  const std::uint64_t even = 1 - (bits & 1);
  const std::uint64_t step = 1 - (((bits ^ e_bits) >> 63) << 1);  // +1 or -1
  bits += step & (0 - (inexact & e_finite & even));
  double odd;
  std::memcpy(&odd, &bits, sizeof odd);
  return static_cast<float>(odd);
}

inline float exact_fma(float a, float b, float c) {
#if defined(__FMA__) || defined(__ARM_FEATURE_FMA)
  return std::fma(a, b, c);
#else
  return exact_fma_emulated(a, b, c);
#endif
}

}  // namespace
}  // namespace spa
