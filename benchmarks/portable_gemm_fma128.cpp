// Built with FMA (benchmarks/CMakeLists.txt); see portable_gemm.hpp.

#include "portable_gemm.hpp"

#include "nn/small_gemm_portable.hpp"

namespace spa::bench {

void portable_gemm_fma128(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                          std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                          float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  detail::small_gemm_tiled(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
}

}  // namespace spa::bench
