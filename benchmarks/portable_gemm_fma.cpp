// Built twice (benchmarks/CMakeLists.txt), once per set of FMA flags, SPA_PORTABLE_GEMM naming
// the function each build defines; see portable_gemm.hpp.

#include "portable_gemm.hpp"

#include "spa/nn/small_gemm_portable.hpp"

namespace spa::bench {

void SPA_PORTABLE_GEMM(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                       std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                       float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  detail::small_gemm_tiled(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
}

}  // namespace spa::bench
