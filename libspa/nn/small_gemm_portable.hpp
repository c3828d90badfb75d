#pragma once
// The portable small_gemm, plain C++ that the compiler vectorises for whatever the translation
// unit targets: SSE2 with the emulated fma on baseline x86-64, NEON's fmla on AArch64. A tile of
// kTileRows x kTileCols elements of C stays in local accumulators while k runs, so C is loaded
// and stored once per tile, not once per k as in a row loop. Each element is still one fma chain
// over k in increasing order from its initial value: the bits of the AVX2 and AVX-512 kernels.
// Included by small_gemm.cpp (the library's portable build) and by benchmarks/portable_gemm_fma.cpp,
// which compiles it with FMA to measure on x86 what a compiler makes of it.

#include <cstdint>

#include "spa/nn/exact_fma.hpp"
#include "spa/nn/small_gemm.hpp"

namespace spa::detail {
namespace {

// 4 x 16 floats: 16 NEON registers of the 32, 8 of AVX2's 16
constexpr std::int64_t kTileRows = 4, kTileCols = 16;

inline float gemm_initial(GemmInit init, const float* bias, const float* c, std::int64_t j) {
  return init == GemmInit::kZero ? 0.0f : init == GemmInit::kBias ? bias[j] : c[j];
}

// C's rows [i0, i0 + R), columns [j0, j0 + W)
template <std::int64_t R, std::int64_t W>
inline void gemm_tile(std::int64_t i0, std::int64_t j0, std::int64_t K, const float* a,
                      std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                      float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  float acc[R][W];
  for (std::int64_t r = 0; r < R; ++r)
    for (std::int64_t j = 0; j < W; ++j)
      acc[r][j] = gemm_initial(init, bias, c + (i0 + r) * ldc, j0 + j);
  for (std::int64_t k = 0; k < K; ++k) {
    const float* __restrict bk = b + k * ldb + j0;
    float ar[R];
    for (std::int64_t r = 0; r < R; ++r) ar[r] = a[(i0 + r) * a_row + k * a_col];
    for (std::int64_t j = 0; j < W; ++j)
      for (std::int64_t r = 0; r < R; ++r) acc[r][j] = exact_fma(ar[r], bk[j], acc[r][j]);
  }
  for (std::int64_t r = 0; r < R; ++r)
    for (std::int64_t j = 0; j < W; ++j) c[(i0 + r) * ldc + j0 + j] = acc[r][j];
}

// the row loop, for the columns [j0, N) right of the last whole tile: C's row is the accumulator
inline void gemm_edge_columns(std::int64_t M, std::int64_t N, std::int64_t j0, std::int64_t K,
                              const float* a, std::int64_t a_row, std::int64_t a_col,
                              const float* b, std::int64_t ldb, float* c, std::int64_t ldc,
                              GemmInit init, const float* bias) {
  for (std::int64_t i = 0; i < M; ++i) {
    float* __restrict ci = c + i * ldc;
    for (std::int64_t j = j0; j < N; ++j) ci[j] = gemm_initial(init, bias, ci, j);
    for (std::int64_t k = 0; k < K; ++k) {
      const float aik = a[i * a_row + k * a_col];
      const float* __restrict bk = b + k * ldb;
      for (std::int64_t j = j0; j < N; ++j) ci[j] = exact_fma(aik, bk[j], ci[j]);
    }
  }
}

// every row of C through tiles W columns wide, from column j0 as far as whole tiles go; returns
// the first column left over
template <std::int64_t W>
inline std::int64_t gemm_column_band(std::int64_t M, std::int64_t N, std::int64_t j0, std::int64_t K,
                                     const float* a, std::int64_t a_row, std::int64_t a_col,
                                     const float* b, std::int64_t ldb, float* c, std::int64_t ldc,
                                     GemmInit init, const float* bias) {
  const std::int64_t end = j0 + (N - j0) / W * W;
  std::int64_t i = 0;
  for (; i + kTileRows <= M; i += kTileRows)
    for (std::int64_t j = j0; j < end; j += W)
      gemm_tile<kTileRows, W>(i, j, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
  for (; i < M; ++i)
    for (std::int64_t j = j0; j < end; j += W)
      gemm_tile<1, W>(i, j, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
  return end;
}

inline void small_gemm_tiled(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                             std::int64_t a_row, std::int64_t a_col, const float* b,
                             std::int64_t ldb, float* c, std::int64_t ldc, GemmInit init,
                             const float* bias) {
  std::int64_t j = gemm_column_band<kTileCols>(M, N, 0, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
  j = gemm_column_band<8>(M, N, j, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
  j = gemm_column_band<4>(M, N, j, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
  if (j < N) gemm_edge_columns(M, N, j, K, a, a_row, a_col, b, ldb, c, ldc, init, bias);
}

}  // namespace
}  // namespace spa::detail
