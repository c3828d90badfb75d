#include "spa/learn/behaviour_cloning.hpp"

#include <stdexcept>
#include <string>

#include "spa/learn/action_box.hpp"

namespace spa {

BehaviourCloning::BehaviourCloning(const LearnerConfig& cfg, int num_agents, int obs_dim,
                                   int act_dim, Rng& init_rng)
    : cfg_(cfg), n_(num_agents), obs_dim_(obs_dim), act_dim_(act_dim), batch_(cfg.batch_size),
      // learner.network = set or attention: one actor for every agent, as the RL learner's
      actor_(network_backend(cfg.backend)
                 .network(nn::MlpShape{shared_networks(cfg) ? 1 : num_agents, obs_dim,
                                       {cfg.actor_hidden.begin(), cfg.actor_hidden.end()}, act_dim, true, {}})),
      adam_(network_backend(cfg.backend)
                .adam(*actor_, {cfg.actor_lr, cfg.adam_beta1, cfg.adam_beta2, cfg.adam_eps})),
      tape_(actor_->make_tape()) {
  cfg_.validate();
  actor_->reset_parameters(init_rng);
  actor_in_.resize(n_, batch_, obs_dim_);
  grad_out_.resize(n_, batch_, act_dim_);
  mu_.resize(n_, batch_, act_dim_);
}

double BehaviourCloning::update(const ReplayBuffer& buffer, Rng& sample_rng) {
  buffer.sample_indices(sample_rng, static_cast<int>(batch_), indices_);
  return update(buffer, indices_);
}

double BehaviourCloning::update(const ReplayBuffer& buffer,
                                const std::vector<std::int64_t>& indices) {
  if (static_cast<std::int64_t>(indices.size()) != n_ * batch_)
    throw std::invalid_argument("BehaviourCloning::update: expected " +
                                std::to_string(n_ * batch_) + " indices, got " +
                                std::to_string(indices.size()));
  const std::int64_t B = batch_, O = obs_dim_, A = act_dim_;
  // --- sample: o_i and mu(o_i) of agent i's own mini-batch ---
  for (std::int64_t i = 0; i < n_; ++i) {
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t t = indices[i * B + b];
      nn::set_columns(actor_in_, i, b, 0, buffer.obs(t) + i * O, O);
      nn::set_columns(mu_, i, b, 0, buffer.mu_action(t) + i * A, A);
    }
  }
  // --- loss: mean_b || pi_i(o_i) - mu(o_i) ||^2;  dL/dpi = 2 (pi - mu) / B ---
  const float* u = actor_->forward(actor_in_, *tape_).data.data();
  float* g = grad_out_.data.data();
  double loss = 0.0;
  for (std::int64_t k = 0; k < n_ * B * A; ++k) {
    const double diff = box_difference(u[k], mu_.data[k], k % A == cfg_.angle_component);
    loss += diff * diff;
    g[k] = static_cast<float>(2.0 * diff / static_cast<double>(B));
  }
  actor_->backward(*tape_, grad_out_, /*param_grads=*/true, /*input_grad=*/false);
  auto& p = actor_->params();
  p.average_shared_grads(n_);  // a shared actor: loss = mean_i L_i
  if (cfg_.grad_clip_norm > 0)
    clip_grad_norm_per_agent(p.grads(), p.segments(), static_cast<int>(p.groups()), cfg_.grad_clip_norm);
  adam_->step(p.values(), p.grads());
  return loss / static_cast<double>(n_ * B);
}

void BehaviourCloning::save(CheckpointWriter& out) const {
  save_network(out, "bc.actor", actor_->params(), *adam_);
}

void BehaviourCloning::load(const CheckpointReader& in) {
  load_network(in, "bc.actor", actor_->params(), *adam_);
}

}  // namespace spa
