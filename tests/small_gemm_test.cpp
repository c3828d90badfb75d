#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "learn/cpu_isa.hpp"
#include "learn/small_gemm.hpp"

using spa::GemmInit;

namespace {

std::vector<float> random_floats(std::size_t n, spa::Rng& rng) {
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(rng.uniform(-1.0, 1.0));
  return v;
}

using GemmFn = void (*)(std::int64_t, std::int64_t, std::int64_t, const float*, std::int64_t,
                        std::int64_t, const float*, std::int64_t, float*, std::int64_t, GemmInit,
                        const float*);

// the builds this CPU can run
std::vector<std::pair<std::string, GemmFn>> builds() {
  std::vector<std::pair<std::string, GemmFn>> out = {{"portable", spa::detail::small_gemm_portable}};
  const spa::CpuIsa isa = spa::cpu_isa();
  if (isa != spa::CpuIsa::kBaseline) out.emplace_back("avx2", spa::detail::small_gemm_avx2);
  if (isa == spa::CpuIsa::kAvx512) out.emplace_back("avx512", spa::detail::small_gemm_avx512);
  return out;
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

TEST_CASE("transpose_matrix: dst[j][i] = src[i][j] for every shape", "[small_gemm]") {
  spa::Rng rng(3);
  for (std::int64_t rows : {1, 2, 15, 16, 17, 51, 64}) {
    for (std::int64_t cols : {1, 2, 15, 16, 33, 64}) {
      const auto src = random_floats(static_cast<std::size_t>(rows * cols), rng);
      std::vector<float> dst(src.size() + 1, -7.0f);
      spa::transpose_matrix(rows, cols, src.data(), dst.data());
      for (std::int64_t i = 0; i < rows; ++i)
        for (std::int64_t j = 0; j < cols; ++j) REQUIRE(dst[j * rows + i] == src[i * cols + j]);
      CHECK(dst.back() == -7.0f);  // nothing written past the end
    }
  }
}
