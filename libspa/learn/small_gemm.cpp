#include "learn/small_gemm.hpp"

#include "learn/cpu_isa.hpp"
#include "learn/small_gemm_kernel.hpp"

namespace spa {

namespace detail {
void small_gemm_portable(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                         std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                         float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  small_gemm_loops(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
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
  if (cpu_isa() == CpuIsa::kAvx512) {
    detail::transpose_avx512(rows, cols, src, dst);
    return;
  }
  for (std::int64_t i = 0; i < rows; ++i)
    for (std::int64_t j = 0; j < cols; ++j) dst[j * rows + i] = src[i * cols + j];
}

}  // namespace spa
