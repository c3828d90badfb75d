#pragma once
// The library's portable small_gemm (libspa/nn/small_gemm_portable.hpp) compiled with FMA, for
// learn_benchmark: what a compiler makes of the plain C++ kernel where FMA is a base instruction,
// as on AArch64. The library's own portable build is for x86-64 CPUs without FMA, where each fma
// is emulated; these two are never called by the library.

#include <cstdint>

#include "nn/small_gemm.hpp"

namespace spa::bench {

/// compiled with -mavx2 -mfma: 256-bit vectors
void portable_gemm_fma256(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                          std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                          float* c, std::int64_t ldc, GemmInit init, const float* bias);

/// compiled with -mfma -mprefer-vector-width=128: NEON's width, four floats per vector
void portable_gemm_fma128(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                          std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                          float* c, std::int64_t ldc, GemmInit init, const float* bias);

}  // namespace spa::bench
