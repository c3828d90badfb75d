#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/nn/layers.hpp"
#include "spa/nn/mlp.hpp"

using spa::nn::Concat;
using spa::nn::Dense;
using spa::nn::MeanPool;
using spa::nn::Parameters;
using spa::nn::Tanh;
using spa::nn::Tensor3;

namespace {

Tensor3 make(std::int64_t g, std::int64_t r, std::int64_t c, std::vector<float> v) {
  Tensor3 t(g, r, c);
  REQUIRE(static_cast<std::int64_t>(v.size()) == t.size());
  t.data = std::move(v);
  return t;
}

}  // namespace

TEST_CASE("layers: dense forward and backward, by hand, per group", "[layers]") {
  Parameters p(2);
  Dense d(p, "fc", 2, 1);
  // group 0: W = [2, 3]^T, b = 1; group 1: W = [-1, 0.5]^T, b = 0
  const float w0[] = {2, 3}, w1[] = {-1, 0.5f};
  std::copy(w0, w0 + 2, p.value(0, 0));
  std::copy(w1, w1 + 2, p.value(0, 1));
  p.value(1, 0)[0] = 1.0f;
  const Tensor3 x = make(2, 2, 2, {1, 2, 0, -1, /*group 1*/ 4, 2, 1, 1});
  Tensor3 z;
  d.forward(p, x, z);
  REQUIRE(z.rows == 2);
  CHECK(z.at(0, 0, 0) == 9.0f);   // 2 + 6 + 1
  CHECK(z.at(0, 1, 0) == -2.0f);  // -3 + 1
  CHECK(z.at(1, 0, 0) == -3.0f);  // -4 + 1
  CHECK(z.at(1, 1, 0) == -0.5f);
  // dL/dz = 1 on row 0 and 2 on row 1 of each group
  const Tensor3 g_z = make(2, 2, 1, {1, 2, 1, 2});
  Tensor3 g_x;
  std::vector<float> scratch;
  d.backward(p, x, g_z, true, &g_x, scratch);
  // dW = x^T g_z: group 0 [1*1 + 0*2, 2*1 - 1*2] = [1, 0]; db = 3
  CHECK(p.grad(0, 0)[0] == 1.0f);
  CHECK(p.grad(0, 0)[1] == 0.0f);
  CHECK(p.grad(1, 0)[0] == 3.0f);
  CHECK(p.grad(0, 1)[0] == 6.0f);  // 4 + 2
  CHECK(p.grad(0, 1)[1] == 4.0f);  // 2 + 2
  // dx = g_z W^T
  CHECK(g_x.at(0, 1, 0) == 4.0f);
  CHECK(g_x.at(0, 1, 1) == 6.0f);
  CHECK(g_x.at(1, 0, 0) == -1.0f);
  CHECK(g_x.at(1, 0, 1) == 0.5f);
  // over the first row only: row 1 contributes nothing
  d.backward(p, x, make(2, 1, 1, {1, 1}), true, nullptr, scratch);
  CHECK(p.grad(0, 0)[1] == 2.0f);
  CHECK(p.grad(1, 1)[0] == 1.0f);
}

TEST_CASE("layers: tanh and its derivative from the output", "[layers]") {
  Tensor3 z = make(1, 1, 3, {0.5f, -2.0f, 0.0f}), y;
  Tanh::forward(z, y);
  CHECK(y.at(0, 0, 0) == Approx(0.46211716).margin(2e-6));
  CHECK(y.at(0, 0, 1) == Approx(-0.96402758).margin(2e-6));
  Tensor3 g;
  Tanh::backward(make(1, 1, 3, {2, 1, 3}), y, g);
  CHECK(g.at(0, 0, 0) == Approx(2 * (1 - 0.46211716 * 0.46211716)).epsilon(1e-5));
  CHECK(g.at(0, 0, 2) == 3.0f);
}

TEST_CASE("layers: mean pooling is order-free and ignores absent members", "[layers]") {
  MeanPool pool(3);
  // one output row of three members [1, 10], [2, 20], [6, 60]; the second absent
  const Tensor3 x = make(1, 3, 2, {1, 10, 2, 20, 6, 60});
  const Tensor3 mask = make(1, 1, 3, {1, 0, 1});
  Tensor3 y;
  pool.forward(x, &mask, y);
  REQUIRE(y.rows == 1);
  CHECK(y.at(0, 0, 0) == 3.5f);
  CHECK(y.at(0, 0, 1) == 35.0f);
  // changing the absent member changes nothing
  Tensor3 x2 = x;
  x2.at(0, 1, 0) = 1e6f;
  Tensor3 y2;
  pool.forward(x2, &mask, y2);
  CHECK(y2.data == y.data);
  Tensor3 g;
  pool.backward(make(1, 1, 2, {4, 8}), &mask, g);
  CHECK(g.data == std::vector<float>{2, 4, 0, 0, 2, 4});
  // no mask: the plain mean; none present: zero
  pool.forward(x, nullptr, y);
  CHECK(y.at(0, 0, 0) == 3.0f);
  const Tensor3 none = make(1, 1, 3, {0, 0, 0});
  pool.forward(x, &none, y);
  CHECK(y.at(0, 0, 1) == 0.0f);
  // shuffled members, random values: the same output to 1e-6
  spa::Rng rng(3);
  Tensor3 r(2, 8 * 3, 5);
  for (auto& v : r.data) v = static_cast<float>(rng.uniform(-1, 1));
  Tensor3 shuffled = r;
  for (std::int64_t g2 = 0; g2 < 2; ++g2)
    for (std::int64_t row = 0; row < 8; ++row)
      std::rotate(shuffled.row(g2, row * 3), shuffled.row(g2, row * 3 + 1), shuffled.row(g2, row * 3 + 3));
  Tensor3 a, b;
  pool.forward(r, nullptr, a);
  pool.forward(shuffled, nullptr, b);
  for (std::int64_t k = 0; k < a.size(); ++k) CHECK(a.data[k] == Approx(b.data[k]).margin(1e-6));
  CHECK_THROWS(MeanPool(0));
}

TEST_CASE("layers: concatenation and its backward", "[layers]") {
  const Tensor3 a = make(2, 1, 1, {1, 2}), b = make(2, 1, 2, {3, 4, 5, 6});
  Tensor3 y;
  Concat::forward({&a, &b}, y);
  CHECK(y.data == std::vector<float>{1, 3, 4, 2, 5, 6});
  Tensor3 g;
  Concat::backward(y, 1, 2, g);
  CHECK(g.data == b.data);
  CHECK_THROWS(Concat::backward(y, 2, 2, g));
}

TEST_CASE("layers: an mlp's gradients match finite differences", "[layers][mlp]") {
  spa::nn::Mlp net(spa::nn::MlpShape{2, 3, {4}, 2, true, {}});
  spa::Rng rng(7);
  net.reset_parameters(rng);
  Tensor3 x(2, 5, 3);
  for (auto& v : x.data) v = static_cast<float>(rng.uniform(-1, 1));
  // L = sum of the outputs times fixed weights c
  Tensor3 c(2, 5, 2);
  for (auto& v : c.data) v = static_cast<float>(rng.uniform(-1, 1));
  auto loss = [&]() {
    spa::nn::MlpTape t;
    const Tensor3& y = net.forward(x, t);
    double s = 0;
    for (std::int64_t k = 0; k < y.size(); ++k) s += static_cast<double>(y.data[k]) * c.data[k];
    return s;
  };
  spa::nn::MlpTape tape;
  net.forward(x, tape);
  const Tensor3 g_x = *net.backward(tape, c, true, true);
  const std::vector<float> grads(net.params().grads(), net.params().grads() + net.params().size());
  const float h = 1e-2f;
  for (std::int64_t k = 0; k < net.params().size(); k += 3) {
    float& w = net.params().values()[k];
    const float keep = w;
    w = keep + h;
    const double up = loss();
    w = keep - h;
    const double down = loss();
    w = keep;
    CHECK(grads[k] == Approx((up - down) / (2 * h)).margin(2e-3));
  }
  for (std::int64_t k = 0; k < x.size(); ++k) {
    const float keep = x.data[k];
    x.data[k] = keep + h;
    const double up = loss();
    x.data[k] = keep - h;
    const double down = loss();
    x.data[k] = keep;
    CHECK(g_x.data[k] == Approx((up - down) / (2 * h)).margin(2e-3));
  }
}
