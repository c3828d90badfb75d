#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "learn/cpu_isa.hpp"
#include "learn/fast_math.hpp"

TEST_CASE("fast_tanh is within 1e-6 of std::tanh and stays in [-1, 1]") {
  std::vector<float> x;
  for (int i = -200000; i <= 200000; ++i) x.push_back(static_cast<float>(i) * 1e-4f);  // [-20, 20]
  for (float v : {0.0f, -0.0f, 1e-8f, -3e-4f, 3.9e-4f, 4.1e-4f, 7.9f, 8.0f, 50.0f, -1e30f})
    x.push_back(v);
  std::vector<float> y(x.size());
  spa::fast_tanh(x.data(), y.data(), static_cast<std::int64_t>(x.size()));
  double worst = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    worst = std::max(worst, std::abs(static_cast<double>(y[i]) - std::tanh(static_cast<double>(x[i]))));
    REQUIRE(y[i] <= 1.0f);
    REQUIRE(y[i] >= -1.0f);
  }
  CHECK(worst < 1e-6);
  // odd, and exact where tanh(x) = x in float
  CHECK(y[200000] == 0.0f);
  float tiny = 1e-8f, out = 0.0f;
  spa::fast_tanh(&tiny, &out, 1);
  CHECK(out == tiny);
  INFO("kernels: " << spa::cpu_isa_name(spa::cpu_isa()));
}

TEST_CASE("fast_tanh works in place and propagates NaN") {
  std::vector<float> v = {0.5f, std::numeric_limits<float>::quiet_NaN(), -2.0f};
  spa::fast_tanh(v.data(), v.data(), 3);
  CHECK(v[0] == Approx(std::tanh(0.5)).margin(1e-6));
  CHECK(std::isnan(v[1]));
  CHECK(v[2] == Approx(std::tanh(-2.0)).margin(1e-6));
}

TEST_CASE("fast_tanh_backward is grad * (1 - y^2)") {
  // 2 * (1 - 0.25) = 1.5; -1 * (1 - 0) = -1; 3 * (1 - 1) = 0
  const float grad[3] = {2.0f, -1.0f, 3.0f}, y[3] = {0.5f, 0.0f, -1.0f};
  float out[3];
  spa::fast_tanh_backward(grad, y, out, 3);
  CHECK(out[0] == 1.5f);
  CHECK(out[1] == -1.0f);
  CHECK(out[2] == 0.0f);
}
