// The AVX-512 kernel of small_gemm.hpp (compiled with -mavx512f; only called after small_gemm.cpp
// found AVX-512F on the CPU). A tile of MR rows of C and up to 64 columns (NV vectors of 16,
// the last one masked) lives in registers while k runs: per k, NV loads of B's row, MR
// broadcasts of A and MR * NV fused multiply-adds. Narrow tiles take more rows, so that enough
// independent chains hide the FMA latency.

#include <immintrin.h>

#include "spa/nn/small_gemm.hpp"

namespace spa {

namespace {

template <int MR, int NV>
inline __attribute__((always_inline)) void tile(std::int64_t K, const float* a, std::int64_t a_row,
                                                std::int64_t a_col, const float* b,
                                                std::int64_t ldb, float* c, std::int64_t ldc,
                                                GemmInit init, const float* bias, __mmask16 last) {
  __m512 acc[MR][NV];
  __mmask16 mask[NV];
#pragma GCC unroll 4
  for (int v = 0; v < NV; ++v) mask[v] = v == NV - 1 ? last : static_cast<__mmask16>(0xFFFF);
  if (init == GemmInit::kAccumulate) {
#pragma GCC unroll 12
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_maskz_loadu_ps(mask[v], c + r * ldc + 16 * v);
  } else {
    __m512 start[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v)
      start[v] = init == GemmInit::kBias ? _mm512_maskz_loadu_ps(mask[v], bias + 16 * v)
                                         : _mm512_setzero_ps();
#pragma GCC unroll 12
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = start[v];
  }
  for (std::int64_t k = 0; k < K; ++k) {
    __m512 row[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) row[v] = _mm512_maskz_loadu_ps(mask[v], b + k * ldb + 16 * v);
#pragma GCC unroll 12
    for (int r = 0; r < MR; ++r) {
      const __m512 air = _mm512_set1_ps(a[r * a_row + k * a_col]);
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_fmadd_ps(air, row[v], acc[r][v]);
    }
  }
#pragma GCC unroll 12
  for (int r = 0; r < MR; ++r)
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) _mm512_mask_storeu_ps(c + r * ldc + 16 * v, mask[v], acc[r][v]);
}

// all M rows of one block of at most 64 columns
template <int NV>
void column_block(std::int64_t M, std::int64_t K, const float* a, std::int64_t a_row,
                  std::int64_t a_col, const float* b, std::int64_t ldb, float* c, std::int64_t ldc,
                  GemmInit init, const float* bias, __mmask16 last) {
  // 24 accumulators for 4 and 3 vectors, 12 to 16 chains for the narrow ones
  constexpr int MR = NV == 4 ? 6 : NV == 3 ? 8 : NV == 2 ? 8 : 12;
  std::int64_t i = 0;
  for (; i + MR <= M; i += MR)
    tile<MR, NV>(K, a + i * a_row, a_row, a_col, b, ldb, c + i * ldc, ldc, init, bias, last);
  for (; i + 2 <= M; i += 2)
    tile<2, NV>(K, a + i * a_row, a_row, a_col, b, ldb, c + i * ldc, ldc, init, bias, last);
  for (; i < M; ++i)
    tile<1, NV>(K, a + i * a_row, a_row, a_col, b, ldb, c + i * ldc, ldc, init, bias, last);
}

}  // namespace

namespace detail {
void small_gemm_avx512(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                       std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                       float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  for (std::int64_t j = 0; j < N; j += 64) {
    const std::int64_t width = N - j < 64 ? N - j : 64;
    const int vectors = static_cast<int>((width + 15) / 16);
    const int tail = static_cast<int>(width % 16);
    const auto last = static_cast<__mmask16>(tail ? (1u << tail) - 1u : 0xFFFFu);
    const float* bias_j = init == GemmInit::kBias ? bias + j : nullptr;
    switch (vectors) {
      case 4: column_block<4>(M, K, a, a_row, a_col, b + j, ldb, c + j, ldc, init, bias_j, last); break;
      case 3: column_block<3>(M, K, a, a_row, a_col, b + j, ldb, c + j, ldc, init, bias_j, last); break;
      case 2: column_block<2>(M, K, a, a_row, a_col, b + j, ldb, c + j, ldc, init, bias_j, last); break;
      default: column_block<1>(M, K, a, a_row, a_col, b + j, ldb, c + j, ldc, init, bias_j, last); break;
    }
  }
}

// 16 x 16 blocks transposed in registers (unpack, then shuffles of pairs, then of 128-bit
// lanes); a block at the edge is loaded and stored under masks
void transpose_avx512(std::int64_t rows, std::int64_t cols, const float* src, float* dst) {
  for (std::int64_t i0 = 0; i0 < rows; i0 += 16) {
    const int h = static_cast<int>(rows - i0 < 16 ? rows - i0 : 16);
    const auto row_mask = static_cast<__mmask16>(h == 16 ? 0xFFFFu : (1u << h) - 1u);
    for (std::int64_t j0 = 0; j0 < cols; j0 += 16) {
      const int w = static_cast<int>(cols - j0 < 16 ? cols - j0 : 16);
      const auto col_mask = static_cast<__mmask16>(w == 16 ? 0xFFFFu : (1u << w) - 1u);
      __m512 r[16], t[16];
      for (int i = 0; i < 16; ++i)
        r[i] = i < h ? _mm512_maskz_loadu_ps(col_mask, src + (i0 + i) * cols + j0) : _mm512_setzero_ps();
      for (int i = 0; i < 8; ++i) {
        t[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
        t[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
      }
      for (int i = 0; i < 4; ++i) {
        r[4 * i] = _mm512_shuffle_ps(t[4 * i], t[4 * i + 2], _MM_SHUFFLE(1, 0, 1, 0));
        r[4 * i + 1] = _mm512_shuffle_ps(t[4 * i], t[4 * i + 2], _MM_SHUFFLE(3, 2, 3, 2));
        r[4 * i + 2] = _mm512_shuffle_ps(t[4 * i + 1], t[4 * i + 3], _MM_SHUFFLE(1, 0, 1, 0));
        r[4 * i + 3] = _mm512_shuffle_ps(t[4 * i + 1], t[4 * i + 3], _MM_SHUFFLE(3, 2, 3, 2));
      }
      for (int i = 0; i < 4; ++i) {
        t[i] = _mm512_shuffle_f32x4(r[i], r[4 + i], 0x88);
        t[4 + i] = _mm512_shuffle_f32x4(r[i], r[4 + i], 0xdd);
        t[8 + i] = _mm512_shuffle_f32x4(r[8 + i], r[12 + i], 0x88);
        t[12 + i] = _mm512_shuffle_f32x4(r[8 + i], r[12 + i], 0xdd);
      }
      for (int i = 0; i < 4; ++i) {
        r[i] = _mm512_shuffle_f32x4(t[i], t[8 + i], 0x88);
        r[8 + i] = _mm512_shuffle_f32x4(t[i], t[8 + i], 0xdd);
        r[4 + i] = _mm512_shuffle_f32x4(t[4 + i], t[12 + i], 0x88);
        r[12 + i] = _mm512_shuffle_f32x4(t[4 + i], t[12 + i], 0xdd);
      }
      // register j now holds column j0 + j of the block: row j0 + j of dst
      for (int j = 0; j < w; ++j) _mm512_mask_storeu_ps(dst + (j0 + j) * rows + i0, row_mask, r[j]);
    }
  }
}

}  // namespace detail

}  // namespace spa
