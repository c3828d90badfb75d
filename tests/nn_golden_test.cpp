#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>

#include "spa/core/rng.hpp"
#include "spa/nn/cpu_isa.hpp"
#include "spa/nn/flat_adam.hpp"
#include "spa/nn/mlp.hpp"

// The network runtime's bits on every CPU and build: ten training steps of an actor and a critic
// of the learners' shapes (forward, backward, Adam, soft update) hash to a value recorded on x86,
// where the AVX-512, AVX2 and baseline builds agree. A build whose kernels round differently
// anywhere (another order of a sum, a fused multiply-add that the source does not write, a tanh
// that differs in one input) fails it, whatever CPU runs it: the AArch64 build under qemu, the
// sanitizer build in CI, an Intel or an AMD x86.

namespace {

std::uint64_t fnv1a(const float* v, std::int64_t n, std::uint64_t h) {
  unsigned char bytes[sizeof(float)];
  for (std::int64_t k = 0; k < n; ++k) {
    std::memcpy(bytes, v + k, sizeof(float));
    for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
  }
  return h;
}

void fill(spa::nn::Tensor3& t, spa::Rng& rng, double lo, double hi) {
  for (float& x : t.data) x = static_cast<float>(rng.uniform(lo, hi));
}

// the hash of every parameter, online and target, after `steps` steps of one network
std::uint64_t train(const spa::nn::MlpShape& shape, std::int64_t rows, int steps, std::uint64_t seed) {
  spa::Rng rng(seed);
  spa::nn::Mlp net(shape), target(shape);
  net.reset_parameters(rng);
  target.params().copy_values_from(net.params());
  spa::FlatAdam adam(net.params().size(), spa::AdamOptions{});
  spa::nn::MlpTape tape;
  spa::nn::Tensor3 x(shape.groups, rows, shape.in), grad(shape.groups, rows, shape.out);
  for (int s = 0; s < steps; ++s) {
    fill(x, rng, -2, 2);
    fill(grad, rng, -1, 1);
    std::memset(net.params().grads(), 0, sizeof(float) * net.params().size());
    net.forward(x, tape);
    net.backward(tape, grad, true, true);
    adam.step(net.params().values(), net.params().grads());
    spa::soft_update(target.params().values(), net.params().values(), net.params().size(), 0.01);
  }
  const auto& out = tape.out.back();
  std::uint64_t h = 14695981039346656037ull;
  h = fnv1a(net.params().values(), net.params().size(), h);
  h = fnv1a(target.params().values(), target.params().size(), h);
  return fnv1a(out.data.data(), out.size(), h);
}

}  // namespace

TEST_CASE("nn: the same bits as recorded on x86, on this CPU and build", "[nn][golden]") {
  INFO("kernels: " << spa::cpu_isa_summary());
  // 3 agents' actors (15 -> 64 -> 64 -> 2, tanh output) over a batch of 32, and a critic over
  // the joint observation-action (51 -> 64 -> 64 -> 1) over 64 rows
  const std::uint64_t actor = train(spa::nn::MlpShape{3, 15, {64, 64}, 2, true, {}}, 32, 10, 1);
  const std::uint64_t critic = train(spa::nn::MlpShape{3, 51, {64, 64}, 1, false, {}}, 64, 10, 2);
  std::printf("nn golden: actor %016llx critic %016llx (%s)\n", static_cast<unsigned long long>(actor),
              static_cast<unsigned long long>(critic), spa::cpu_isa_summary().c_str());
  CHECK(actor == 0xab23021d4a88f7f7ull);
  CHECK(critic == 0x6072a5778bd118bcull);
}
