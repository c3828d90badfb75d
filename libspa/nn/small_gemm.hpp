#pragma once
// The matrix products of the learners' networks, written for their sizes (a few dozen rows, 1 to
// 64 columns, inner dimensions 1 to 64). One LibTorch baddbmm of such matrices is several
// microseconds of dispatch, shape checks and BLAS set-up around a sub-microsecond product; these
// kernels are called on raw floats and do only the product.
//
// Every element of C is one chain of fused multiply-adds (one rounding each) over k in
// increasing order, starting from its initial value (zero, the bias, or C itself). The AVX-512
// and AVX2 kernels (register tiles of different shapes: small_gemm_avx512.cpp,
// small_gemm_avx2.cpp) and the portable loop all keep exactly that chain, so they give the same
// bits on every CPU, and a matrix's result never depends on which other matrices are computed
// beside it (the packed seeds rely on it). tests/small_gemm_test.cpp compares every build the
// CPU runs with the portable one bit for bit. No torch in this header.

#include <cstdint>

namespace spa {

/// What C starts from before the products are added.
enum class GemmInit {
  kZero,        ///< C = A B
  kBias,        ///< C[i][j] = bias[j] + (A B)[i][j]
  kAccumulate,  ///< C += A B
};

/// C[i][j] = init + sum_{k < K} A(i, k) * B[k][j] for i < M, j < N, where
/// A(i, k) = a[i * a_row + k * a_col] (a_row = K, a_col = 1 for a row-major A; a_row = 1,
/// a_col = M for the transpose of a row-major [K, M] matrix), B is row-major with row stride
/// ldb, C row-major with row stride ldc. C must not overlap A, B or bias.
void small_gemm(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                float* c, std::int64_t ldc, GemmInit init, const float* bias = nullptr);

/// dst[j * rows + i] = src[i * cols + j]: the transpose of a row-major [rows, cols] matrix.
void transpose_matrix(std::int64_t rows, std::int64_t cols, const float* src, float* dst);

/// The builds themselves, for the tests and benchmarks that compare them; call one only when
/// the CPU has its instructions (cpu_has in cpu_isa.hpp).
namespace detail {
using SmallGemmFn = void (*)(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                             std::int64_t a_row, std::int64_t a_col, const float* b,
                             std::int64_t ldb, float* c, std::int64_t ldc, GemmInit init,
                             const float* bias);
using TransposeFn = void (*)(std::int64_t rows, std::int64_t cols, const float* src, float* dst);
void small_gemm_avx512(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                       std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                       float* c, std::int64_t ldc, GemmInit init, const float* bias);
void small_gemm_avx2(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                     std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                     float* c, std::int64_t ldc, GemmInit init, const float* bias);
void small_gemm_portable(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                         std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                         float* c, std::int64_t ldc, GemmInit init, const float* bias);
void transpose_avx512(std::int64_t rows, std::int64_t cols, const float* src, float* dst);
void transpose_avx2(std::int64_t rows, std::int64_t cols, const float* src, float* dst);
void transpose_portable(std::int64_t rows, std::int64_t cols, const float* src, float* dst);
}  // namespace detail

}  // namespace spa
