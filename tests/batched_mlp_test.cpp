#include <catch2/catch.hpp>

#include "learn/batched_mlp.hpp"

namespace {

spa::BatchedMlp make_net(bool tanh_output) {
  spa::BatchedMlp net(spa::BatchedMlpOptions(3, 5, {8, 6}, 2).tanh_output(tanh_output));
  spa::Rng rng(11);
  net->reset_parameters(rng);
  return net;
}

}  // namespace

TEST_CASE("batched mlp: layout, views and LibTorch's default init bounds", "[batched_mlp]") {
  auto net = make_net(true);
  CHECK(net->num_layers() == 3);
  CHECK(net->weight(0).sizes() == torch::IntArrayRef({3, 5, 8}));
  CHECK(net->bias(2).sizes() == torch::IntArrayRef({3, 1, 2}));
  CHECK(net->flat().numel() == 3 * (5 * 8 + 8 + 8 * 6 + 6 + 6 * 2 + 2));
  // parameters are views of the flat buffer
  net->flat().zero_();
  CHECK(net->weight(1).abs().sum().item<float>() == 0.0f);
  spa::Rng rng(1);
  net->reset_parameters(rng);
  CHECK(net->weight(0).abs().max().item<float>() <= 1.0f / std::sqrt(5.0f));
  CHECK(net->bias(1).abs().max().item<float>() <= 1.0f / std::sqrt(8.0f));
  CHECK(net->weight(0).abs().max().item<float>() > 0.3f);
  // agents have their own parameters
  CHECK_FALSE(torch::equal(net->weight(0)[0], net->weight(0)[1]));
  auto copy = spa::copy_of(net);
  CHECK(torch::equal(copy->flat(), net->flat()));
  copy->flat().add_(1.0);
  CHECK_FALSE(torch::equal(copy->flat(), net->flat()));
}

TEST_CASE("batched mlp: equals n separate networks, forward and backward", "[batched_mlp]") {
  for (bool tanh_output : {false, true}) {
    auto net = make_net(tanh_output);
    torch::manual_seed(5);
    auto x = torch::randn({3, 4, 5});
    auto grad_out = torch::randn({3, 4, 2});
    spa::MlpTape tape;
    const auto y = net->forward(x, tape).clone();
    CHECK(torch::allclose(y, net->forward(x), 1e-6, 1e-6));
    const auto grad_in = net->backward(tape, grad_out, true, true).clone();
    for (int a = 0; a < 3; ++a) {
      auto ref = spa::unbatched_agent(net, a);
      auto xa = x[a].clone().requires_grad_(true);
      auto ya = ref->forward(xa);
      CHECK(torch::allclose(ya, y[a], 1e-5, 1e-6));
      (ya * grad_out[a]).sum().backward();
      CHECK(torch::allclose(xa.grad(), grad_in[a], 1e-5, 1e-6));
      // Sequential: Linear, Tanh, Linear, Tanh, Linear[, Tanh]
      for (int k = 0; k < 3; ++k) {
        auto linear = ref[2 * k]->as<torch::nn::Linear>();
        const auto gw = net->grad_flat()
                            .narrow(0, net->segments()[2 * k].offset, 3 * net->segments()[2 * k].per_agent)
                            .view(net->weight(k).sizes())[a];
        CHECK(torch::allclose(linear->weight.grad().t(), gw, 1e-5, 1e-6));
        const auto gb = net->grad_flat()
                            .narrow(0, net->segments()[2 * k + 1].offset, 3 * net->segments()[2 * k + 1].per_agent)
                            .view({3, -1})[a];
        CHECK(torch::allclose(linear->bias.grad(), gb, 1e-5, 1e-6));
      }
    }
  }
}

TEST_CASE("batched mlp: backward over the first rows only, and from the pre-activation",
          "[batched_mlp]") {
  auto net = make_net(true);
  torch::manual_seed(9);
  auto x = torch::randn({3, 6, 5});
  spa::MlpTape tape;
  net->forward(x, tape);
  const auto pre = tape.out_pre.narrow(1, 0, 4).clone();
  auto g_pre = torch::randn({3, 4, 2});
  const auto gi = net->backward(tape, g_pre, true, true, 4, /*grad_is_pre=*/true).clone();
  const auto grads = net->grad_flat().clone();
  // the same through a forward on the first 4 rows, with dL/dy = g_pre / (1 - y^2)
  spa::MlpTape tape4;
  const auto y4 = net->forward(x.narrow(1, 0, 4).contiguous(), tape4).clone();
  const auto gi4 = net->backward(tape4, g_pre / (1 - y4 * y4), true, true).clone();
  CHECK(torch::allclose(gi, gi4, 1e-4, 1e-5));
  CHECK(torch::allclose(grads, net->grad_flat(), 1e-4, 1e-5));
  CHECK_THROWS(net->forward(torch::zeros({2, 4, 5})));
}
