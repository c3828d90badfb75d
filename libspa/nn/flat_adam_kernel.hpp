#pragma once
// The loops of flat_adam.hpp, compiled once per build (flat_adam.cpp for the baseline,
// flat_adam_isa.cpp built once per ISA, avx2 and avx512); cpu_isa() picks one. Their multiply-adds are written
// out as fmas, at the places GCC's contraction put them in the AVX-512 build that trained the
// runs of record on a Zen 5 (the target_clones of this file before that build was split): with
// them fused on every ISA, those runs come back from their seeds on any x86 CPU
// (docs/performance.md, "Same bits on every CPU"). Compiled with -ffp-contract=off, so nothing
// else is fused, and -fno-math-errno, without which the sqrt blocks vectorisation.

#include <cmath>
#include <cstdint>

#include "spa/nn/exact_fma.hpp"

namespace spa {
namespace {

inline void adam_kernel(float* __restrict params, const float* __restrict grads,
                        float* __restrict m, float* __restrict v, std::int64_t size, float b1,
                        float b2, float one_minus_b1, float one_minus_b2, float inv_sqrt_bc2,
                        float eps, float step_size) {
  for (std::int64_t k = 0; k < size; ++k) {
    const float g = grads[k];
    m[k] = exact_fma(b1, m[k], one_minus_b1 * g);
    v[k] = exact_fma(b2, v[k], one_minus_b2 * g * g);
    params[k] -= step_size * m[k] / exact_fma(std::sqrt(v[k]), inv_sqrt_bc2, eps);
  }
}

inline void soft_update_kernel(float* __restrict target, const float* __restrict online,
                               std::int64_t size, float t) {
  for (std::int64_t k = 0; k < size; ++k) target[k] = exact_fma(t, online[k] - target[k], target[k]);
}

}  // namespace
}  // namespace spa
