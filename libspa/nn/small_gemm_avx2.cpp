// The AVX2 + FMA kernels of small_gemm.hpp (compiled with -mavx2 -mfma; only called after
// cpu_isa() chose them). As in the AVX-512 kernel, a tile of MR rows of C and NV vectors of 8
// columns lives in registers while k runs: per k, NV loads of B's row, MR broadcasts of A and
// MR * NV fused multiply-adds, so each element of C is one chain over k in increasing order, the
// portable loop's. With 16 ymm registers the main tile is 6 x 16 (12 accumulators, 2 of B, 1
// broadcast: BLIS's Haswell shape); a block of at most 8 columns takes 12 rows, and a single row
// (the bias gradients, acting at batch 1) up to 64 columns, so that every tile has at least 8
// independent chains to cover the FMA latency (4 to 5 cycles, 2 per cycle, on Zen 3 and
// Haswell). Only a ragged last vector is loaded under a mask and stored lane by lane.

#include <immintrin.h>

#include <cstring>

#include "spa/nn/small_gemm.hpp"

namespace spa {

namespace {

// the last vector of a block narrower than a multiple of 8: its lanes, and their mask for loads
struct Tail {
  __m256i mask;
  int lanes;
};

Tail tail_of(std::int64_t width) {
  const int lanes = width % 8 ? static_cast<int>(width % 8) : 8;
  return {_mm256_cmpgt_epi32(_mm256_set1_epi32(lanes), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)),
          lanes};
}

// the first `lanes` floats of x at p, through a buffer: a masked store costs several times a
// plain one on AMD's cores, and memcpy of a few floats less
inline __attribute__((always_inline)) void store_lanes(float* p, __m256 x, int lanes) {
  alignas(32) float part[8];
  _mm256_store_ps(part, x);
  std::memcpy(p, part, static_cast<std::size_t>(lanes) * sizeof(float));
}

template <int MR, int NV, bool kMasked>
inline __attribute__((always_inline)) void tile(std::int64_t K, const float* a, std::int64_t a_row,
                                                std::int64_t a_col, const float* b,
                                                std::int64_t ldb, float* c, std::int64_t ldc,
                                                GemmInit init, const float* bias, Tail last) {
  // vector v of a row at p: the last one under the mask when the block is ragged
  auto load = [last](int v, const float* p) {
    return kMasked && v == NV - 1 ? _mm256_maskload_ps(p, last.mask) : _mm256_loadu_ps(p);
  };
  __m256 acc[MR][NV];
  if (init == GemmInit::kAccumulate) {
#pragma GCC unroll 12
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 8
      for (int v = 0; v < NV; ++v) acc[r][v] = load(v, c + r * ldc + 8 * v);
  } else {
    __m256 start[NV];
#pragma GCC unroll 8
    for (int v = 0; v < NV; ++v)
      start[v] = init == GemmInit::kBias ? load(v, bias + 8 * v) : _mm256_setzero_ps();
#pragma GCC unroll 12
    for (int r = 0; r < MR; ++r)
#pragma GCC unroll 8
      for (int v = 0; v < NV; ++v) acc[r][v] = start[v];
  }
  for (std::int64_t k = 0; k < K; ++k) {
    __m256 row[NV];
#pragma GCC unroll 8
    for (int v = 0; v < NV; ++v) row[v] = load(v, b + k * ldb + 8 * v);
#pragma GCC unroll 12
    for (int r = 0; r < MR; ++r) {
      const __m256 air = _mm256_broadcast_ss(a + r * a_row + k * a_col);
#pragma GCC unroll 8
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_fmadd_ps(air, row[v], acc[r][v]);
    }
  }
#pragma GCC unroll 12
  for (int r = 0; r < MR; ++r) {
#pragma GCC unroll 8
    for (int v = 0; v < NV; ++v) {
      float* p = c + r * ldc + 8 * v;
      if (kMasked && v == NV - 1) store_lanes(p, acc[r][v], last.lanes);
      else _mm256_storeu_ps(p, acc[r][v]);
    }
  }
}

// the M % MR rows left below the full tiles, as one tile
template <int MR, int NV, bool kMasked>
void rows_left(std::int64_t rows, std::int64_t K, const float* a, std::int64_t a_row,
               std::int64_t a_col, const float* b, std::int64_t ldb, float* c, std::int64_t ldc,
               GemmInit init, const float* bias, Tail last) {
  if constexpr (MR > 1) {
    if (rows == MR) {
      tile<MR, NV, kMasked>(K, a, a_row, a_col, b, ldb, c, ldc, init, bias, last);
      return;
    }
    rows_left<MR - 1, NV, kMasked>(rows, K, a, a_row, a_col, b, ldb, c, ldc, init, bias, last);
  } else if (rows == 1) {
    tile<1, NV, kMasked>(K, a, a_row, a_col, b, ldb, c, ldc, init, bias, last);
  }
}

// all M rows of one block of at most 16 columns
template <int NV, bool kMasked>
void column_block(std::int64_t M, std::int64_t K, const float* a, std::int64_t a_row,
                  std::int64_t a_col, const float* b, std::int64_t ldb, float* c, std::int64_t ldc,
                  GemmInit init, const float* bias, Tail last) {
  constexpr int MR = NV == 2 ? 6 : 12;
  std::int64_t i = 0;
  for (; i + MR <= M; i += MR)
    tile<MR, NV, kMasked>(K, a + i * a_row, a_row, a_col, b, ldb, c + i * ldc, ldc, init, bias, last);
  rows_left<MR - 1, NV, kMasked>(M - i, K, a + i * a_row, a_row, a_col, b, ldb, c + i * ldc, ldc,
                                 init, bias, last);
}

// one row of C, up to 64 columns (NV vectors) at a time
template <int NV>
void one_row_block(std::int64_t width, std::int64_t K, const float* a, std::int64_t a_col,
                   const float* b, std::int64_t ldb, float* c, GemmInit init, const float* bias) {
  if (width % 8) tile<1, NV, true>(K, a, 0, a_col, b, ldb, c, 0, init, bias, tail_of(width));
  else tile<1, NV, false>(K, a, 0, a_col, b, ldb, c, 0, init, bias, tail_of(width));
}

void one_row(std::int64_t N, std::int64_t K, const float* a, std::int64_t a_col, const float* b,
             std::int64_t ldb, float* c, GemmInit init, const float* bias) {
  for (std::int64_t j = 0; j < N; j += 64) {
    const std::int64_t width = N - j < 64 ? N - j : 64;
    const float* bias_j = init == GemmInit::kBias ? bias + j : nullptr;
    switch ((width + 7) / 8) {
      case 8: one_row_block<8>(width, K, a, a_col, b + j, ldb, c + j, init, bias_j); break;
      case 7: one_row_block<7>(width, K, a, a_col, b + j, ldb, c + j, init, bias_j); break;
      case 6: one_row_block<6>(width, K, a, a_col, b + j, ldb, c + j, init, bias_j); break;
      case 5: one_row_block<5>(width, K, a, a_col, b + j, ldb, c + j, init, bias_j); break;
      case 4: one_row_block<4>(width, K, a, a_col, b + j, ldb, c + j, init, bias_j); break;
      case 3: one_row_block<3>(width, K, a, a_col, b + j, ldb, c + j, init, bias_j); break;
      case 2: one_row_block<2>(width, K, a, a_col, b + j, ldb, c + j, init, bias_j); break;
      default: one_row_block<1>(width, K, a, a_col, b + j, ldb, c + j, init, bias_j); break;
    }
  }
}

}  // namespace

namespace detail {

namespace {

// Fewer than 8 columns of C from a transposed A (the output layers' weight gradients, 1 and 2
// wide) would use 1 or 2 lanes of each vector. C^T = B^T A^T has them as its rows: A^T is
// row-major as it lies and B^T a transposed A, so C^T is computed in place of C, 64 of C's rows
// at a time, through a buffer. Each element is the same chain: fma(b, a, acc) == fma(a, b, acc).
void few_columns(std::int64_t M, std::int64_t N, std::int64_t K, const float* a, std::int64_t a_col,
                 const float* b, std::int64_t ldb, float* c, std::int64_t ldc, GemmInit init,
                 const float* bias) {
  alignas(32) float ct[7 * 64];  // C^T's rows j < N, 64 columns
  for (std::int64_t i0 = 0; i0 < M; i0 += 64) {
    const std::int64_t rows = M - i0 < 64 ? M - i0 : 64;
    for (std::int64_t j = 0; j < N; ++j)
      for (std::int64_t i = 0; i < rows; ++i)
        ct[j * 64 + i] = init == GemmInit::kZero   ? 0.0f
                         : init == GemmInit::kBias ? bias[j]
                                                   : c[(i0 + i) * ldc + j];
    // A'(j, k) = B[k][j]; B'[k][i] = A(i0 + i, k) = a[i0 + i + k a_col]
    small_gemm_avx2(N, rows, K, b, 1, ldb, a + i0, a_col, ct, 64, GemmInit::kAccumulate, nullptr);
    for (std::int64_t j = 0; j < N; ++j)
      for (std::int64_t i = 0; i < rows; ++i) c[(i0 + i) * ldc + j] = ct[j * 64 + i];
  }
}

}  // namespace

void small_gemm_avx2(std::int64_t M, std::int64_t N, std::int64_t K, const float* a,
                     std::int64_t a_row, std::int64_t a_col, const float* b, std::int64_t ldb,
                     float* c, std::int64_t ldc, GemmInit init, const float* bias) {
  if (M == 1) {
    one_row(N, K, a, a_col, b, ldb, c, init, bias);
    return;
  }
  if (N < 8 && M >= 8 && a_row == 1) {
    few_columns(M, N, K, a, a_col, b, ldb, c, ldc, init, bias);
    return;
  }
  for (std::int64_t j = 0; j < N; j += 16) {
    const std::int64_t width = N - j < 16 ? N - j : 16;
    const Tail last = tail_of(width);
    const float* bias_j = init == GemmInit::kBias ? bias + j : nullptr;
    const bool ragged = width % 8 != 0;
    if (width > 8) {
      if (ragged) column_block<2, true>(M, K, a, a_row, a_col, b + j, ldb, c + j, ldc, init, bias_j, last);
      else column_block<2, false>(M, K, a, a_row, a_col, b + j, ldb, c + j, ldc, init, bias_j, last);
    } else {
      if (ragged) column_block<1, true>(M, K, a, a_row, a_col, b + j, ldb, c + j, ldc, init, bias_j, last);
      else column_block<1, false>(M, K, a, a_row, a_col, b + j, ldb, c + j, ldc, init, bias_j, last);
    }
  }
}

// 8 x 8 blocks transposed in registers (unpack, shuffles of pairs, then swaps of 128-bit lanes);
// a block at the edge is loaded under a mask and stored lane by lane
void transpose_avx2(std::int64_t rows, std::int64_t cols, const float* src, float* dst) {
  for (std::int64_t i0 = 0; i0 < rows; i0 += 8) {
    const int h = static_cast<int>(rows - i0 < 8 ? rows - i0 : 8);
    for (std::int64_t j0 = 0; j0 < cols; j0 += 8) {
      const int w = static_cast<int>(cols - j0 < 8 ? cols - j0 : 8);
      const __m256i col_mask = tail_of(w).mask;
      __m256 r[8], t[8];
      for (int i = 0; i < 8; ++i) {
        const float* p = src + (i0 + i) * cols + j0;
        r[i] = i >= h ? _mm256_setzero_ps() : w == 8 ? _mm256_loadu_ps(p) : _mm256_maskload_ps(p, col_mask);
      }
      for (int i = 0; i < 4; ++i) {
        t[2 * i] = _mm256_unpacklo_ps(r[2 * i], r[2 * i + 1]);
        t[2 * i + 1] = _mm256_unpackhi_ps(r[2 * i], r[2 * i + 1]);
      }
      for (int i = 0; i < 2; ++i) {
        r[4 * i] = _mm256_shuffle_ps(t[4 * i], t[4 * i + 2], _MM_SHUFFLE(1, 0, 1, 0));
        r[4 * i + 1] = _mm256_shuffle_ps(t[4 * i], t[4 * i + 2], _MM_SHUFFLE(3, 2, 3, 2));
        r[4 * i + 2] = _mm256_shuffle_ps(t[4 * i + 1], t[4 * i + 3], _MM_SHUFFLE(1, 0, 1, 0));
        r[4 * i + 3] = _mm256_shuffle_ps(t[4 * i + 1], t[4 * i + 3], _MM_SHUFFLE(3, 2, 3, 2));
      }
      for (int i = 0; i < 4; ++i) {
        t[i] = _mm256_permute2f128_ps(r[i], r[4 + i], 0x20);
        t[4 + i] = _mm256_permute2f128_ps(r[i], r[4 + i], 0x31);
      }
      // register j now holds column j0 + j of the block: row j0 + j of dst
      for (int j = 0; j < w; ++j) {
        float* p = dst + (j0 + j) * rows + i0;
        if (h == 8) _mm256_storeu_ps(p, t[j]);
        else store_lanes(p, t[j], h);
      }
    }
  }
}

}  // namespace detail

}  // namespace spa
