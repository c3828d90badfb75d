#include <catch2/catch.hpp>

#include <cmath>

#include "nn/mlp.hpp"
#include "nn_torch.hpp"

using spa::test::bias;
using spa::test::to_tensor3;
using spa::test::to_torch;
using spa::test::values;
using spa::test::weight;

namespace {

spa::nn::Mlp make_net(bool tanh_output) {
  spa::nn::Mlp net(spa::nn::MlpShape{3, 5, {8, 6}, 2, tanh_output});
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
