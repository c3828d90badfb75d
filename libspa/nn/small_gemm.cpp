// The portable build of small_gemm.hpp (baseline x86-64, and the reference the other builds are
// tested against) and the dispatch to the build cpu_isa() chose.

#include "spa/nn/small_gemm.hpp"

#include "spa/nn/cpu_isa.hpp"
#include "spa/nn/small_gemm_portable.hpp"

namespace spa {

namespace detail {

// register tiles in plain C++ (small_gemm_portable.hpp), one exact_fma rounding per step, as the
// vector kernels' FMA instructions do
void small_gemm_portable(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                         std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                         float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  small_gemm_tiled(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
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
