#pragma once
// The portable loops behind small_gemm.hpp. Included by small_gemm.cpp (baseline x86-64) and
// small_gemm_avx2.cpp (compiled with -mavx2 -mfma); the anonymous namespace gives each
// translation unit its own copy, so the linker never merges the AVX2 build into the baseline one.

#include <cmath>
#include <cstdint>

#include "learn/small_gemm.hpp"

namespace spa {
namespace {

/// Row by row: C's row is the accumulator and B's rows stream past it, so the j loop
/// vectorises; std::fma keeps one rounding per step, as the AVX-512 kernel does (with -mfma it is
/// an instruction, on a CPU without FMA a correct but slow library call).
void small_gemm_loops(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                      std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                      float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  for (std::int64_t i = 0; i < M; ++i) {
    float* __restrict ci = c + i * ldc;
    if (init == GemmInit::kZero)
      for (std::int64_t j = 0; j < N; ++j) ci[j] = 0.0f;
    else if (init == GemmInit::kBias)
      for (std::int64_t j = 0; j < N; ++j) ci[j] = bias[j];
    for (std::int64_t k = 0; k < K; ++k) {
      const float aik = a[i * a_row + k * a_col];
      const float* __restrict bk = b + k * ldb;
      for (std::int64_t j = 0; j < N; ++j) ci[j] = std::fma(aik, bk[j], ci[j]);
    }
  }
}

}  // namespace
}  // namespace spa
