#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/nn/cpu_isa.hpp"
#include "spa/nn/small_gemm.hpp"

using spa::GemmInit;

namespace {

std::vector<float> random_floats(std::size_t n, spa::Rng& rng) {
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(rng.uniform(-1.0, 1.0));
  return v;
}

// the builds of one kernel this CPU can run, whatever SPA_ISA chose for the dispatch
template <class Fn>
std::vector<std::pair<std::string, Fn>> runnable(Fn portable, Fn avx2, Fn avx512) {
  std::vector<std::pair<std::string, Fn>> out = {{"portable", portable}};
  if (spa::cpu_has(spa::CpuIsa::kAvx2)) out.emplace_back("avx2", avx2);
  if (spa::cpu_has(spa::CpuIsa::kAvx512)) out.emplace_back("avx512", avx512);
  return out;
}

std::vector<std::pair<std::string, spa::detail::SmallGemmFn>> builds() {
  return runnable<spa::detail::SmallGemmFn>(spa::detail::small_gemm_portable, spa::detail::small_gemm_avx2,
                                            spa::detail::small_gemm_avx512);
}

std::vector<std::pair<std::string, spa::detail::TransposeFn>> transposes() {
  return runnable<spa::detail::TransposeFn>(spa::detail::transpose_portable, spa::detail::transpose_avx2,
                                            spa::detail::transpose_avx512);
}

}  // namespace

TEST_CASE("small_gemm: a hand-computed product, with bias, zero and accumulate", "[small_gemm]") {
  // A [2, 3], B [3, 2]
  const float a[] = {1, 2, 3, 4, 5, 6};
  const float b[] = {1, -1, 0, 2, 0.5f, 0};
  const float bias[] = {10, 20};
  float c[4];
  spa::small_gemm(2, 2, 3, a, 3, 1, b, 2, c, 2, GemmInit::kZero);
  // row 0: 1*1 + 2*0 + 3*0.5 = 2.5, 1*-1 + 2*2 + 3*0 = 3; row 1: 4 + 0 + 3 = 7, -4 + 10 = 6
  CHECK(c[0] == 2.5f);
  CHECK(c[1] == 3.0f);
  CHECK(c[2] == 7.0f);
  CHECK(c[3] == 6.0f);
  spa::small_gemm(2, 2, 3, a, 3, 1, b, 2, c, 2, GemmInit::kBias, bias);
  CHECK(c[0] == 12.5f);
  CHECK(c[3] == 26.0f);
  spa::small_gemm(2, 2, 3, a, 3, 1, b, 2, c, 2, GemmInit::kAccumulate);
  CHECK(c[0] == 15.0f);
  CHECK(c[3] == 32.0f);
  // A given as the transpose of a row-major [3, 2] matrix: A(i, k) = at[k * 2 + i]
  const float at[] = {1, 4, 2, 5, 3, 6};
  spa::small_gemm(2, 2, 3, at, 1, 2, b, 2, c, 2, GemmInit::kZero);
  CHECK(c[0] == 2.5f);
  CHECK(c[2] == 7.0f);
  // a constant A (both strides 0): the column sums of B
  const float one = 1.0f;
  spa::small_gemm(1, 2, 3, &one, 0, 0, b, 2, c, 2, GemmInit::kZero);
  CHECK(c[0] == 1.5f);
  CHECK(c[1] == 1.0f);
}

TEST_CASE("small_gemm: every build gives the same bits, close to a double-precision product",
          "[small_gemm]") {
  spa::Rng rng(7);
  const auto fns = builds();
  INFO("dispatched build: " << spa::cpu_isa_name(spa::cpu_isa()) << ", builds compared: " << fns.size());
  for (std::int64_t M : {1, 2, 5, 6, 13, 32, 96}) {
    for (std::int64_t N : {1, 2, 3, 15, 16, 17, 51, 64, 65, 130}) {
      for (std::int64_t K : {1, 15, 64}) {
        for (bool transposed : {false, true}) {
          const std::int64_t ldb = N + 3, ldc = N + 1;  // strides wider than the rows
          const auto a = random_floats(static_cast<std::size_t>(M * K), rng);
          const auto b = random_floats(static_cast<std::size_t>(K * ldb), rng);
          const auto bias = random_floats(static_cast<std::size_t>(N), rng);
          const auto c0 = random_floats(static_cast<std::size_t>(M * ldc), rng);
          const std::int64_t a_row = transposed ? 1 : K, a_col = transposed ? M : 1;
          for (GemmInit init : {GemmInit::kZero, GemmInit::kBias, GemmInit::kAccumulate}) {
            std::vector<std::vector<float>> results;
            for (const auto& [name, fn] : fns) {
              auto c = c0;
              fn(M, N, K, a.data(), a_row, a_col, b.data(), ldb, c.data(), ldc, init, bias.data());
              results.push_back(c);
            }
            auto dispatched = c0;
            spa::small_gemm(M, N, K, a.data(), a_row, a_col, b.data(), ldb, dispatched.data(), ldc,
                            init, bias.data());
            INFO("M " << M << " N " << N << " K " << K << " transposed " << transposed);
            for (const auto& r : results) REQUIRE(std::memcmp(r.data(), results[0].data(), r.size() * 4) == 0);
            REQUIRE(std::memcmp(dispatched.data(), results[0].data(), dispatched.size() * 4) == 0);
            double worst = 0.0;
            for (std::int64_t i = 0; i < M; ++i) {
              for (std::int64_t j = 0; j < ldc; ++j) {
                const float got = results[0][i * ldc + j];
                if (j >= N) {  // columns past N are never written
                  REQUIRE(got == c0[i * ldc + j]);
                  continue;
                }
                double want = init == GemmInit::kZero   ? 0.0
                              : init == GemmInit::kBias ? bias[j]
                                                        : c0[i * ldc + j];
                for (std::int64_t k = 0; k < K; ++k)
                  want += static_cast<double>(a[i * a_row + k * a_col]) * b[k * ldb + j];
                worst = std::max(worst, std::abs(want - got));
              }
            }
            CHECK(worst < 1e-5 * static_cast<double>(K + 1));
          }
        }
      }
    }
  }
}

TEST_CASE("small_gemm: every build equals the portable one bit for bit at the learners' shapes",
          "[small_gemm]") {
  // every M <= 40 and N <= 70 (all tile and mask edges of both vector kernels), K through 15..64
  // (the layers' widths and batch) and the 1- and 2-wide products of the output layers' backward
  // pass; both layouts of A, the constant A of the bias sums, all three initial values
  spa::Rng rng(11);
  const auto fns = builds();
  INFO("builds compared: " << fns.size());
  const auto a = random_floats(40 * 64, rng), b = random_floats(64 * 73, rng);
  const auto bias = random_floats(70, rng), c0 = random_floats(40 * 71, rng);
  const float one = 1.0f;
  std::vector<float> want, got;
  std::int64_t products = 0;
  for (std::int64_t M = 1; M <= 40; ++M) {
    for (std::int64_t N = 1; N <= 70; ++N) {
      const std::int64_t ldb = N + 3, ldc = N + 1;
      const std::int64_t K = (M * 7 + N * 3) % 3 == 0 ? 1 + (M + N) % 2 : 15 + (M * 13 + N * 5) % 50;
      for (int layout = 0; layout < 3; ++layout) {
        // 0: row-major A [M, K]; 1: the transpose of a row-major [K, M]; 2: ones (bias sums)
        const float* ap = layout == 2 ? &one : a.data();
        const std::int64_t a_row = layout == 0 ? K : layout == 1 ? 1 : 0;
        const std::int64_t a_col = layout == 0 ? 1 : layout == 1 ? M : 0;
        for (GemmInit init : {GemmInit::kZero, GemmInit::kBias, GemmInit::kAccumulate}) {
          want.assign(c0.begin(), c0.begin() + M * ldc);
          fns[0].second(M, N, K, ap, a_row, a_col, b.data(), ldb, want.data(), ldc, init, bias.data());
          for (std::size_t f = 1; f < fns.size(); ++f) {
            got.assign(c0.begin(), c0.begin() + M * ldc);
            fns[f].second(M, N, K, ap, a_row, a_col, b.data(), ldb, got.data(), ldc, init, bias.data());
            if (std::memcmp(got.data(), want.data(), got.size() * sizeof(float)) != 0) {
              INFO(fns[f].first << " differs: M " << M << " N " << N << " K " << K << " layout "
                                << layout << " init " << static_cast<int>(init));
              FAIL();
            }
          }
          ++products;
        }
      }
    }
  }
  CHECK(products == 40 * 70 * 9);
}

TEST_CASE("small_gemm: every build equals the portable one over all of K = 15..64", "[small_gemm]") {
  spa::Rng rng(12);
  const auto fns = builds();
  for (std::int64_t K = 15; K <= 64; ++K) {
    for (std::int64_t M : {1, 2, 7, 32}) {
      for (std::int64_t N : {1, 2, 15, 51, 64}) {
        const auto a = random_floats(static_cast<std::size_t>(M * K), rng);
        const auto b = random_floats(static_cast<std::size_t>(K * N), rng);
        const auto bias = random_floats(static_cast<std::size_t>(N), rng);
        for (bool transposed : {false, true}) {
          const std::int64_t a_row = transposed ? 1 : K, a_col = transposed ? M : 1;
          std::vector<float> want(static_cast<std::size_t>(M * N), 0.5f);
          fns[0].second(M, N, K, a.data(), a_row, a_col, b.data(), N, want.data(), N, GemmInit::kBias,
                        bias.data());
          for (std::size_t f = 1; f < fns.size(); ++f) {
            std::vector<float> got(want.size(), 0.5f);
            fns[f].second(M, N, K, a.data(), a_row, a_col, b.data(), N, got.data(), N,
                          GemmInit::kBias, bias.data());
            INFO(fns[f].first << ": M " << M << " N " << N << " K " << K << " transposed " << transposed);
            REQUIRE(std::memcmp(got.data(), want.data(), got.size() * sizeof(float)) == 0);
          }
        }
      }
    }
  }
}

TEST_CASE("transpose_matrix: dst[j][i] = src[i][j] for every shape and build", "[small_gemm]") {
  spa::Rng rng(3);
  for (std::int64_t rows : {1, 2, 7, 8, 9, 15, 16, 17, 51, 64}) {
    for (std::int64_t cols : {1, 2, 7, 8, 15, 16, 33, 64}) {
      const auto src = random_floats(static_cast<std::size_t>(rows * cols), rng);
      for (const auto& [name, fn] : transposes()) {
        std::vector<float> dst(src.size() + 1, -7.0f);
        fn(rows, cols, src.data(), dst.data());
        INFO(name << ": rows " << rows << " cols " << cols);
        for (std::int64_t i = 0; i < rows; ++i)
          for (std::int64_t j = 0; j < cols; ++j) REQUIRE(dst[j * rows + i] == src[i * cols + j]);
        CHECK(dst.back() == -7.0f);  // nothing written past the end
      }
      std::vector<float> dispatched(src.size());
      spa::transpose_matrix(rows, cols, src.data(), dispatched.data());
      CHECK(dispatched[dispatched.size() - 1] == src[(rows - 1) * cols + cols - 1]);
    }
  }
}
