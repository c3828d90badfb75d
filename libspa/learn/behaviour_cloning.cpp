#include "learn/behaviour_cloning.hpp"

#include <cstring>

#include "learn/action_box.hpp"

namespace spa {

BehaviourCloning::BehaviourCloning(const LearnerConfig& cfg, int num_agents, int obs_dim,
                                   int act_dim, Rng& init_rng)
    : cfg_(cfg), n_(num_agents), obs_dim_(obs_dim), act_dim_(act_dim), batch_(cfg.batch_size),
      actor_(BatchedMlpOptions(num_agents, obs_dim,
                               {cfg.actor_hidden.begin(), cfg.actor_hidden.end()}, act_dim)
                 .tanh_output(true)),
      adam_(actor_->flat().numel(), {cfg.actor_lr, cfg.adam_beta1, cfg.adam_beta2, cfg.adam_eps}) {
  cfg_.validate();
  actor_->reset_parameters(init_rng);
  actor_in_ = torch::zeros({n_, batch_, obs_dim_});
  grad_out_ = torch::zeros({n_, batch_, act_dim_});
  mu_.resize(n_ * batch_ * act_dim_);
}

double BehaviourCloning::update(const ReplayBuffer& buffer, Rng& sample_rng) {
  buffer.sample_indices(sample_rng, static_cast<int>(batch_), indices_);
  return update(buffer, indices_);
}

double BehaviourCloning::update(const ReplayBuffer& buffer,
                                const std::vector<std::int64_t>& indices) {
  TORCH_CHECK(static_cast<std::int64_t>(indices.size()) == n_ * batch_,
              "BehaviourCloning::update: expected ", n_ * batch_, " indices, got ", indices.size());
  c10::InferenceMode inference;
  const std::int64_t B = batch_, O = obs_dim_, A = act_dim_;
  // --- sample: o_i and mu(o_i) of agent i's own mini-batch ---
  float* in = actor_in_.data_ptr<float>();
  for (std::int64_t i = 0; i < n_; ++i) {
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t t = indices[i * B + b], row = i * B + b;
      std::memcpy(in + row * O, buffer.obs(t) + i * O, O * sizeof(float));
      std::memcpy(mu_.data() + row * A, buffer.mu_action(t) + i * A, A * sizeof(float));
    }
  }
  // --- loss: mean_b || pi_i(o_i) - mu(o_i) ||^2;  dL/dpi = 2 (pi - mu) / B ---
  const auto& pi = actor_->forward(actor_in_, tape_);
  const float* u = pi.data_ptr<float>();
  float* g = grad_out_.data_ptr<float>();
  double loss = 0.0;
  for (std::int64_t k = 0; k < n_ * B * A; ++k) {
    const double diff = box_difference(u[k], mu_[k], k % A == cfg_.angle_component);
    loss += diff * diff;
    g[k] = static_cast<float>(2.0 * diff / static_cast<double>(B));
  }
  actor_->backward(tape_, grad_out_, /*param_grads=*/true, /*input_grad=*/false);
  if (cfg_.grad_clip_norm > 0)
    clip_grad_norm_per_agent(actor_->grad_flat().data_ptr<float>(), actor_->segments(),
                             static_cast<int>(n_), cfg_.grad_clip_norm);
  adam_.step(actor_->flat().data_ptr<float>(), actor_->grad_flat().data_ptr<float>());
  return loss / static_cast<double>(n_ * B);
}

void BehaviourCloning::save(CheckpointWriter& out) const {
  const auto bytes = static_cast<std::size_t>(actor_->flat().numel()) * sizeof(float);
  out.put("bc.actor", actor_->flat().data_ptr<float>(), bytes);
  auto& adam = const_cast<FlatAdam&>(adam_);
  out.put("bc.adam.m", adam.first_moment().data(), bytes);
  out.put("bc.adam.v", adam.second_moment().data(), bytes);
  const std::int64_t steps = adam.steps();
  out.put("bc.adam.steps", &steps, sizeof(steps));
}

void BehaviourCloning::load(const CheckpointReader& in) {
  const auto bytes = static_cast<std::size_t>(actor_->flat().numel()) * sizeof(float);
  in.get("bc.actor", actor_->flat().data_ptr<float>(), bytes);
  in.get("bc.adam.m", adam_.first_moment().data(), bytes);
  in.get("bc.adam.v", adam_.second_moment().data(), bytes);
  std::int64_t steps = 0;
  in.get("bc.adam.steps", &steps, sizeof(steps));
  adam_.set_steps(steps);
}

}  // namespace spa
