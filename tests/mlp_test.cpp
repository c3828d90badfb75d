#include <catch2/catch.hpp>

#include <cmath>

#include "spa/nn/mlp.hpp"
#include "nn_torch.hpp"

using spa::test::bias;
using spa::test::to_tensor3;
using spa::test::to_torch;
using spa::test::values;
using spa::test::weight;

namespace {

spa::nn::Mlp make_net(bool tanh_output) {
  spa::nn::Mlp net(spa::nn::MlpShape{3, 5, {8, 6}, 2, tanh_output, {}});
  spa::Rng rng(11);
  net.reset_parameters(rng);
  return net;
}

}  // namespace

TEST_CASE("mlp: named tensors, flat layout and LibTorch's default init bounds", "[mlp]") {
  auto net = make_net(true);
  CHECK(net.num_layers() == 3);
  const auto& t = net.params().tensors();
  REQUIRE(t.size() == 6);
  CHECK(t[0].name == "layer0.weight");
  CHECK(t[1].name == "layer0.bias");
  CHECK(t[5].name == "layer2.bias");
  // layer by layer, weight [groups, in, out] before bias [groups, 1, out]
  CHECK(t[1].offset == 3 * 5 * 8);
  CHECK(t[2].offset == 3 * (5 * 8 + 8));
  CHECK(weight(net, 0).sizes() == torch::IntArrayRef({3, 5, 8}));
  CHECK(bias(net, 2).sizes() == torch::IntArrayRef({3, 1, 2}));
  CHECK(net.params().size() == 3 * (5 * 8 + 8 + 8 * 6 + 6 + 6 * 2 + 2));
  values(net).zero_();
  CHECK(weight(net, 1).abs().sum().item<float>() == 0.0f);
  spa::Rng rng(1);
  net.reset_parameters(rng);
  CHECK(weight(net, 0).abs().max().item<float>() <= 1.0f / std::sqrt(5.0f));
  CHECK(bias(net, 1).abs().max().item<float>() <= 1.0f / std::sqrt(8.0f));
  CHECK(weight(net, 0).abs().max().item<float>() > 0.3f);
  // groups have their own parameters; copies their own storage
  CHECK_FALSE(torch::equal(weight(net, 0)[0], weight(net, 0)[1]));
  spa::nn::Mlp copy = net;
  CHECK(torch::equal(values(copy), values(net)));
  values(copy).add_(1.0);
  CHECK_FALSE(torch::equal(values(copy), values(net)));
  CHECK_THROWS_WITH(net.params().tensor("layer9.weight"),
                    Catch::Contains("layer9.weight") && Catch::Contains("layer0.bias"));
}

TEST_CASE("mlp: equals n separate torch networks, forward and backward", "[mlp]") {
  for (bool tanh_output : {false, true}) {
    auto net = make_net(tanh_output);
    torch::manual_seed(5);
    const auto x = torch::randn({3, 4, 5});
    const auto grad_out = torch::randn({3, 4, 2});
    const auto x3 = to_tensor3(x), g3 = to_tensor3(grad_out);
    spa::nn::MlpTape tape;
    const auto y = to_torch(net.forward(x3, tape));
    const auto grad_in = to_torch(*net.backward(tape, g3, true, true));
    for (int a = 0; a < 3; ++a) {
      auto ref = spa::test::unbatched_agent(net, a);
      auto xa = x[a].clone().requires_grad_(true);
      auto ya = ref->forward(xa);
      CHECK(torch::allclose(ya, y[a], 1e-5, 1e-6));
      (ya * grad_out[a]).sum().backward();
      CHECK(torch::allclose(xa.grad(), grad_in[a], 1e-5, 1e-6));
      std::vector<torch::Tensor> ref_grads;
      for (auto& p : ref->parameters()) ref_grads.push_back(p.grad().flatten());
      CHECK(torch::allclose(spa::test::agent_flat(net, net.params().grads(), a),
                            torch::cat(ref_grads), 1e-5, 1e-6));
    }
  }
}

TEST_CASE("mlp: backward over the first rows only, and from the pre-activation", "[mlp]") {
  auto net = make_net(true);
  torch::manual_seed(9);
  const auto x = to_tensor3(torch::randn({3, 6, 5}));
  spa::nn::MlpTape tape;
  net.forward(x, tape);
  const auto g_pre = torch::randn({3, 4, 2});
  const auto gi = to_torch(*net.backward(tape, to_tensor3(g_pre), true, true, /*grad_is_pre=*/true));
  const auto grads = spa::test::grads(net).clone();
  // the same through a forward on the first 4 rows, with dL/dy = g_pre / (1 - y^2)
  const auto x4 = to_tensor3(to_torch(x).narrow(1, 0, 4));
  spa::nn::MlpTape tape4;
  const auto y4 = to_torch(net.forward(x4, tape4));
  const auto gi4 = to_torch(*net.backward(tape4, to_tensor3(g_pre / (1 - y4 * y4)), true, true));
  CHECK(torch::allclose(gi, gi4, 1e-4, 1e-5));
  CHECK(torch::allclose(grads, spa::test::grads(net), 1e-4, 1e-5));
  CHECK_THROWS(net.forward(spa::nn::Tensor3(2, 4, 5), tape));
  CHECK(net.backward(tape4, to_tensor3(g_pre), true, /*input_grad=*/false) == nullptr);
}

// --- a set input (DeepSets) and a shared network ----------------------------------------------

namespace {

// rows of [own (3) | 4 records of (2 values, presence)], one group shared by 2 groups of input
constexpr int kOwn = 3, kRecords = 4, kMember = 3;

spa::nn::Mlp make_set_net(std::int64_t groups) {
  spa::nn::MlpShape shape{groups, kOwn + kRecords * kMember, {8}, 1, false, {}};
  shape.set = {kRecords, kMember, kMember - 1, {6, 5}};
  spa::nn::Mlp net(shape);
  spa::Rng rng(3);
  net.reset_parameters(rng);
  return net;
}

// x [G, R, in] with random values, presence 1 for the first `present` records of each row and 0
// (the record zeroed) after
torch::Tensor set_rows(std::int64_t G, std::int64_t R, int present) {
  torch::manual_seed(17);
  auto x = torch::randn({G, R, kOwn + kRecords * kMember});
  for (int s = 0; s < kRecords; ++s) {
    auto rec = x.slice(2, kOwn + s * kMember, kOwn + (s + 1) * kMember);
    if (s < present) rec.select(2, kMember - 1).fill_(1.0);
    else rec.zero_();
  }
  return x;
}

}  // namespace

TEST_CASE("mlp: a set input is order-free, ignores padding, and does not grow with the set", "[mlp][set]") {
  auto net = make_set_net(1);
  CHECK(net.has_set());
  CHECK(net.own_in() == kOwn);
  CHECK(net.params().tensors()[0].name == "encoder.layer0.weight");
  CHECK(net.params().tensor("layer0.weight").rows == kOwn + 5);  // own | pooled summary
  spa::nn::MlpTape tape;
  const auto x = set_rows(2, 5, 3);
  const auto y = to_torch(net.forward(to_tensor3(x), tape));

  // the records in another order (the presence flags move with them): the same output
  auto shuffled = x.clone();
  const int order[kRecords] = {2, 0, 1, 3};
  for (int s = 0; s < kRecords; ++s)
    shuffled.slice(2, kOwn + s * kMember, kOwn + (s + 1) * kMember)
        .copy_(x.slice(2, kOwn + order[s] * kMember, kOwn + (order[s] + 1) * kMember));
  CHECK(torch::allclose(to_torch(net.forward(to_tensor3(shuffled), tape)), y, 0, 1e-6));

  // a padding record's values change nothing (its presence flag stays 0)
  auto padded = x.clone();
  padded.slice(2, kOwn + 3 * kMember, kOwn + 3 * kMember + 2).fill_(7.5);
  CHECK(torch::equal(to_torch(net.forward(to_tensor3(padded), tape)), y));
  // a present record's values do
  auto moved = x.clone();
  moved.select(2, kOwn).add_(0.5);
  CHECK_FALSE(torch::allclose(to_torch(net.forward(to_tensor3(moved), tape)), y, 0, 1e-4));

  // the same weights read a set of another size: one record, or a row with none present
  spa::nn::MlpShape one = net.shape();
  one.in = kOwn + kMember;
  one.set.members = 1;
  spa::nn::Mlp single(one);
  CHECK(single.params().size() == net.params().size());
}

TEST_CASE("mlp: a set input and a shared network equal torch modules, forward and backward",
          "[mlp][set]") {
  auto net = make_set_net(1);
  const auto x = set_rows(2, 5, 2);
  torch::manual_seed(23);
  const auto grad_out = torch::randn({2, 5, 1});
  spa::nn::MlpTape tape;
  const auto y = to_torch(net.forward(to_tensor3(x), tape));
  const auto grad_in = to_torch(*net.backward(tape, to_tensor3(grad_out), true, true));
  // the statement: encoder over each record, mean over the present ones, MLP over (own, mean);
  // both groups of rows through the one network, its gradient the sum over them
  auto encoder = spa::test::unbatched_stack(net, 0, "encoder.", 2, true);
  auto head = spa::test::unbatched_stack(net, 0, "", 2, false);
  auto xr = x.clone().requires_grad_(true);
  const auto rows = xr.reshape({10, -1});
  const auto records = rows.slice(1, kOwn).reshape({10, kRecords, kMember});
  // the presence flags weight the mean as constants (the mask); the encoder reads them as inputs
  const auto present = records.select(2, kMember - 1).detach();
  const auto phi = encoder->forward(records.reshape({10 * kRecords, kMember})).reshape({10, kRecords, -1});
  const auto pooled = (phi * present.unsqueeze(2)).sum(1) / present.sum(1, true).clamp_min(1);
  const auto ref = head->forward(torch::cat({rows.slice(1, 0, kOwn), pooled}, 1)).reshape({2, 5, 1});
  CHECK(torch::allclose(ref, y, 1e-5, 1e-6));
  (ref * grad_out).sum().backward();
  CHECK(torch::allclose(xr.grad(), grad_in, 1e-5, 1e-6));
  std::vector<torch::Tensor> ref_grads;
  for (auto* seq : {&encoder, &head})
    for (auto& p : (*seq)->parameters()) ref_grads.push_back(p.grad().flatten());
  CHECK(torch::allclose(spa::test::all_flat(net, net.params().grads(), 0), torch::cat(ref_grads),
                        1e-5, 1e-6));

  // a backward over the first rows only (the actor's critic pass) equals that of those rows
  const auto part = to_torch(*net.backward(tape, to_tensor3(grad_out.slice(1, 0, 3).contiguous()), false, true));
  CHECK(torch::allclose(part, grad_in.slice(1, 0, 3), 1e-6, 1e-7));
}
