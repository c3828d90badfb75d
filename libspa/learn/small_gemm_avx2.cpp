// The AVX2 + FMA build of the loops in small_gemm_kernel.hpp; only called after small_gemm.cpp
// found both on the CPU.

#include "learn/small_gemm_kernel.hpp"

namespace spa {

namespace detail {
void small_gemm_avx2(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                     std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                     float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  small_gemm_loops(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
}

}  // namespace detail

}  // namespace spa
