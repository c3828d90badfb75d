// The torch backend's networks (libspa/learn_torch/torch_modules.cpp) through nn::Network: the MLP
// and the set network against the native ones, value for value and gradient for gradient; the
// attention critic against what attention means (order and padding of the records, a hand case).

#include <catch2/catch.hpp>

#include <cmath>

#include "spa/learn/network_backend.hpp"
#include "spa/learn_torch/torch_backend.hpp"
#include "spa/learn_torch/torch_modules.hpp"
#include "spa/nn/mlp.hpp"
#include "nn_torch.hpp"

using spa::nn::MlpShape;
using spa::nn::Network;
using spa::nn::Tensor3;

namespace {

const spa::NetworkBackend& torch_backend() {
  spa::register_torch_backend();
  return spa::network_backend(spa::Backend::kTorch);
}

// a set row: own columns, then `members` records of `member_in` columns whose column `presence`
// is 1 or 0 (the last record of every other row absent, its other columns garbage)
Tensor3 set_input(std::int64_t G, std::int64_t R, const MlpShape& s, std::uint64_t seed) {
  spa::Rng rng(seed);
  Tensor3 x(G, R, s.in);
  for (auto& v : x.data) v = static_cast<float>(rng.uniform(-1, 1));
  const std::int64_t own = s.in - s.set.members * s.set.member_in;
  for (std::int64_t g = 0; g < G; ++g)
    for (std::int64_t r = 0; r < R; ++r)
      for (std::int64_t m = 0; m < s.set.members; ++m)
        x.at(g, r, own + m * s.set.member_in + s.set.presence) =
            m == s.set.members - 1 && r % 2 == 1 ? 0.0f : 1.0f;
  return x;
}

double max_abs_diff(const float* a, const float* b, std::int64_t n) {
  double d = 0.0;
  for (std::int64_t k = 0; k < n; ++k) d = std::max(d, std::fabs(static_cast<double>(a[k]) - b[k]));
  return d;
}

// forward, the parameters' and the input's gradients over the first `rows` rows, both runtimes
void check_same_as_native(const MlpShape& shape, std::int64_t G, const Tensor3& x, std::int64_t rows,
                          bool grad_is_pre) {
  spa::nn::Mlp native(shape);
  auto torch_net = torch_backend().network(shape);
  spa::Rng a(3), b(3);
  native.reset_parameters(a);
  torch_net->reset_parameters(b);
  // the same draws into the same named tensors
  REQUIRE(torch_net->params().size() == native.params().size());
  for (std::size_t k = 0; k < native.params().tensors().size(); ++k) {
    CHECK(torch_net->params().tensors()[k].name == native.params().tensors()[k].name);
    CHECK(torch_net->params().tensors()[k].offset == native.params().tensors()[k].offset);
  }
  CHECK(std::equal(native.params().values(), native.params().values() + native.params().size(),
                   torch_net->params().values()));
  auto tn = native.make_tape(), tt = torch_net->make_tape();
  const Tensor3& yn = native.forward(x, *tn);
  const Tensor3& yt = torch_net->forward(x, *tt);
  REQUIRE(yt.groups == yn.groups);
  REQUIRE(yt.rows == yn.rows);
  CHECK(max_abs_diff(yn.data.data(), yt.data.data(), yn.size()) < 1e-5);
  if (shape.tanh_output)
    CHECK(max_abs_diff(native.pre_output(*tn).data.data(), torch_net->pre_output(*tt).data.data(), yn.size()) < 1e-5);
  Tensor3 g(G, rows, shape.out);
  spa::Rng rng(8);
  for (auto& v : g.data) v = static_cast<float>(rng.uniform(-1, 1));
  const Tensor3* dn = native.backward(*tn, g, true, true, grad_is_pre);
  const Tensor3* dt = torch_net->backward(*tt, g, true, true, grad_is_pre);
  REQUIRE(dn);
  REQUIRE(dt);
  REQUIRE(dt->rows == rows);
  REQUIRE(dt->cols == shape.in);
  CHECK(max_abs_diff(dn->data.data(), dt->data.data(), dn->size()) < 1e-5);
  CHECK(max_abs_diff(native.params().grads(), torch_net->params().grads(), native.params().size()) < 1e-5);
  // a spent tape is refused, as the native one holds its pass until the next forward
  CHECK_THROWS_WITH(torch_net->backward(*tt, g, true, false), Catch::Contains("no forward pass"));
}

}  // namespace

TEST_CASE("torch modules: the MLP equals the native one, per agent and shared", "[torch]") {
  const Tensor3 x = set_input(3, 5, MlpShape{3, 7, {}, 1, false, {}}, 1);
  for (bool tanh_output : {false, true}) {
    INFO("tanh_output " << tanh_output);
    check_same_as_native(MlpShape{3, 7, {8, 6}, 2, tanh_output, {}}, 3, x, 5, false);
    check_same_as_native(MlpShape{3, 7, {8, 6}, 2, tanh_output, {}}, 3, x, 3, tanh_output);  // first rows only
    check_same_as_native(MlpShape{1, 7, {8}, 2, tanh_output, {}}, 3, x, 4, false);           // shared
  }
}

TEST_CASE("torch modules: the set network equals the native one", "[torch]") {
  MlpShape s{1, 4 + 3 * 5, {8}, 1, false, {3, 5, 4, {6, 5}, 0}};
  const Tensor3 x = set_input(4, 6, s, 2);
  check_same_as_native(s, 4, x, 6, false);
  check_same_as_native(s, 4, x, 2, false);
  s.groups = 4;
  check_same_as_native(s, 4, x, 6, false);
  s.set.presence = -1;  // every record present
  check_same_as_native(s, 4, x, 6, false);
}

TEST_CASE("torch modules: the attention critic's tensors, names and shapes", "[torch]") {
  const MlpShape s{1, 4 + 3 * 5, {8}, 1, false, {3, 5, 4, {8}, 2}};
  const auto specs = spa::torch_nn::layer_specs(s);
  std::vector<std::string> names;
  for (const auto& l : specs) names.push_back(l.name);
  CHECK(names == std::vector<std::string>{"encoder.layer0", "own_encoder.layer0", "attention.query",
                                          "attention.key", "attention.value", "layer0", "layer1"});
  CHECK(specs[1].in == 4);   // the own columns
  CHECK(specs[5].in == 4 + 8);  // own columns | the heads' summaries
  auto net = torch_backend().network(s);
  CHECK(net->params().tensor("attention.key.weight").rows == 8);
  // the native runtime has no attention network and says so
  CHECK_THROWS_WITH(spa::network_backend(spa::Backend::kNative).network(s), Catch::Contains("attention"));
}

TEST_CASE("torch modules: attention ignores the records' order and the absent ones", "[torch]") {
  const std::int64_t K = 4, M = 5, own = 3;
  const MlpShape s{1, own + K * M, {8}, 1, false, {K, M, 4, {8}, 2}};
  auto net = torch_backend().network(s);
  spa::Rng rng(5);
  net->reset_parameters(rng);
  Tensor3 x = set_input(2, 3, s, 9);
  auto tape = net->make_tape();
  const std::vector<float> y0 = net->forward(x, *tape).data;
  // records reversed: the same Q
  Tensor3 swapped = x;
  for (std::int64_t g = 0; g < 2; ++g)
    for (std::int64_t r = 0; r < 3; ++r)
      for (std::int64_t m = 0; m < K; ++m)
        for (std::int64_t c = 0; c < M; ++c)
          swapped.at(g, r, own + m * M + c) = x.at(g, r, own + (K - 1 - m) * M + c);
  const std::vector<float> y1 = net->forward(swapped, *tape).data;
  CHECK(max_abs_diff(y0.data(), y1.data(), static_cast<std::int64_t>(y0.size())) < 1e-6);
  // an absent record's other columns change nothing
  Tensor3 garbage = x;
  for (std::int64_t c = 0; c < M; ++c)
    if (c != 4) garbage.at(0, 1, own + (K - 1) * M + c) = 7.0f;
  CHECK(net->forward(garbage, *tape).data == y0);
  // a present one does
  garbage.at(0, 0, own + 0 * M + 0) += 0.5f;
  CHECK(net->forward(garbage, *tape).data != y0);
  // no record present: the summary is zero, the output finite
  Tensor3 none = x;
  for (std::int64_t m = 0; m < K; ++m) none.at(1, 2, own + m * M + 4) = 0.0f;
  for (float v : net->forward(none, *tape).data) CHECK(std::isfinite(v));
}

TEST_CASE("torch modules: one head over one present record returns that record's value", "[torch]") {
  // K = 2 records of 2 columns (the presence last), own 1 column; encoder widths {2}, one head.
  // With record 1 absent, softmax gives record 0 weight 1: the summary is v_0 =
  // tanh(W_v e_0 + b_v), e_0 = tanh(W_e r_0 + b_e); the MLP (one layer) reads (own | summary).
  const MlpShape s{1, 1 + 2 * 2, {}, 1, false, {2, 2, 1, {2}, 1}};
  auto net = torch_backend().network(s);
  auto& p = net->params();
  auto set = [&](const std::string& name, std::vector<float> v) {
    const auto& t = p.tensor(name);
    REQUIRE(static_cast<std::int64_t>(v.size()) == t.rows * t.cols);
    std::copy(v.begin(), v.end(), p.values() + t.offset);
  };
  for (const auto& t : p.tensors()) std::fill(p.values() + t.offset, p.values() + t.offset + t.rows * t.cols, 0.0f);
  set("encoder.layer0.weight", {0.5f, -1.0f, 0.0f, 0.0f});  // [in 2, out 2]: e = tanh(0.5 r, -r)
  set("attention.value.weight", {1.0f, 0.0f, 0.0f, 2.0f});  // v = tanh(e0, 2 e1)
  set("layer0.weight", {1.0f, 1.0f, 1.0f});                 // Q = own + v0 + v1
  Tensor3 x(1, 1, 5);
  x.data = {0.25f, 0.8f, 1.0f, -3.0f, 0.0f};  // own 0.25; record 0 (0.8, present); record 1 absent
  auto tape = net->make_tape();
  const float q = net->forward(x, *tape).data[0];
  const double e0 = std::tanh(0.5 * 0.8 + 0.0 * 1.0), e1 = std::tanh(-1.0 * 0.8);
  // the presence column is part of the record the encoder reads: weight rows are (r0, presence)
  CHECK(q == Approx(0.25 + std::tanh(e0) + std::tanh(2.0 * e1)).epsilon(1e-6));
}
