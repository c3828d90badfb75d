// The portable build of small_gemm.hpp (baseline x86-64, and the reference the other builds are
// tested against) and the dispatch to the build cpu_isa() chose.

#include "nn/small_gemm.hpp"

#include "nn/cpu_isa.hpp"
#include "nn/exact_fma.hpp"

namespace spa {

namespace detail {

// Row by row: C's row is the accumulator and B's rows stream past it, so the j loop vectorises;
// exact_fma keeps one rounding per step, as the vector kernels' FMA instructions do.
void small_gemm_portable(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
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
      for (std::int64_t j = 0; j < N; ++j) ci[j] = exact_fma(aik, bk[j], ci[j]);
    }
  }
}

void transpose_portable(std::int64_t rows, std::int64_t cols, const float* src, float* dst) {
  for (std::int64_t i = 0; i < rows; ++i)
    for (std::int64_t j = 0; j < cols; ++j) dst[j * rows + i] = src[i * cols + j];
}

}  // namespace detail

void small_gemm(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  switch (cpu_isa()) {
    case CpuIsa::kAvx512: detail::small_gemm_avx512(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias); return;
    case CpuIsa::kAvx2: detail::small_gemm_avx2(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias); return;
    case CpuIsa::kBaseline: detail::small_gemm_portable(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias); return;
  }
}

void transpose_matrix(std::int64_t rows, std::int64_t cols, const float* src, float* dst) {
  switch (cpu_isa()) {
    case CpuIsa::kAvx512: detail::transpose_avx512(rows, cols, src, dst); return;
    case CpuIsa::kAvx2: detail::transpose_avx2(rows, cols, src, dst); return;
    case CpuIsa::kBaseline: detail::transpose_portable(rows, cols, src, dst); return;
  }
}

}  // namespace spa
