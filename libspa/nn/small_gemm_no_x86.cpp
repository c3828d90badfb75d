// Built instead of small_gemm_avx2.cpp and small_gemm_avx512.cpp where the target is not x86
// (ARM, POWER, RISC-V): their intrinsics do not exist there. cpu_has() is false for both
// builds on such a CPU, so cpu_isa() never chooses them and the tests skip them; the names
// forward to the portable loop only so that the dispatch and the tests link unchanged.

#include "spa/nn/small_gemm.hpp"

namespace spa::detail {

void small_gemm_avx2(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                     std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                     float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  small_gemm_portable(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
}

void small_gemm_avx512(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                       std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                       float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  small_gemm_portable(M, N, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
}

void transpose_avx2(std::int64_t rows, std::int64_t cols, const float* src, float* dst) {
  transpose_portable(rows, cols, src, dst);
}

void transpose_avx512(std::int64_t rows, std::int64_t cols, const float* src, float* dst) {
  transpose_portable(rows, cols, src, dst);
}

}  // namespace spa::detail
