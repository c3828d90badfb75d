// One update of every agent (SPEC 7), as typical MADDPG code writes it: per agent its own
// torch::nn modules and Adam, autograd, one loop over the agents. This is the statement of the
// update to read against the paper: Algorithm 1 with MADDPG's critic loss, target and actor loss
// (the paper's equ-critic-on, equ-y-on, equ-actor-on), SPA-MARL's target y^SPA (equ-y-spa) and
// actor loss L^SPA = L_actor + alpha_i L_dac (equ-actor-spawhole, with L_dac of equ-actor-spa;
// naive: every sample cloned), and MATD3 (docs/learners.md, "Another base learner").
// libspa/learn/learner.cpp computes the same thing over libspa/nn's layers;
// tests/learner_test.cpp checks the two against each other for every flag read here, and
// learn_benchmark times this file as its per-agent baseline.

#include "reference_update.hpp"

#include <algorithm>
#include <stdexcept>

#include "learn/learner.hpp"
#include "nn_torch.hpp"

namespace spa {

namespace {

torch::optim::AdamOptions adam_options(const LearnerConfig& cfg, double lr) {
  return torch::optim::AdamOptions(lr).betas({cfg.adam_beta1, cfg.adam_beta2}).eps(cfg.adam_eps);
}

torch::nn::Sequential without_output_tanh(nn::Mlp& net, int agent) {
  return test::unbatched_agent(net, agent, /*output_tanh=*/false);
}

torch::nn::Sequential unbatched_agent(nn::Mlp& net, int agent) {
  return test::unbatched_agent(net, agent);
}

// one field of the mini-batch's transitions: [B, width], width covering all agents
torch::Tensor gather(const ReplayBuffer& buffer, const std::vector<std::int64_t>& rows,
                     const float* (ReplayBuffer::*field)(std::int64_t) const, std::int64_t width) {
  auto out = torch::empty({static_cast<std::int64_t>(rows.size()), width});
  float* p = out.data_ptr<float>();
  for (std::size_t k = 0; k < rows.size(); ++k)
    std::copy_n((buffer.*field)(rows[k]), width, p + k * width);
  return out;
}

// x modulo 2 into [-1, 1): the periodic angle u1 = phi / pi (SPEC 2)
torch::Tensor wrap(const torch::Tensor& x) { return x - 2 * torch::floor((x + 1) / 2); }

// an action [B, A] back into the box: the periodic component wraps, the others are clipped
torch::Tensor into_box(const torch::Tensor& u, int periodic) {
  auto columns = u.unbind(1);
  for (int c = 0; c < static_cast<int>(columns.size()); ++c)
    columns[c] = c == periodic ? wrap(columns[c]) : columns[c].clamp(-1, 1);
  return torch::stack(columns, 1);
}

// the cloning distance |pi - mu|^2 per sample, in the box: the angle's difference wraps (SPEC 7)
torch::Tensor clone_distance(const torch::Tensor& pi, const torch::Tensor& mu, int periodic) {
  auto diff = (pi - mu).unbind(1);
  if (periodic >= 0) diff[periodic] = wrap(diff[periodic]);
  return torch::stack(diff, 1).pow(2).sum(1);
}

torch::Tensor flat_grad(torch::nn::Sequential& net) {
  std::vector<torch::Tensor> grads;
  for (auto& p : net->parameters()) grads.push_back(p.grad().flatten());
  return torch::cat(grads);
}

// theta' <- theta' + tau (theta - theta')
void soft_update(torch::nn::Sequential& target, torch::nn::Sequential& online, double tau) {
  auto t = target->parameters(), p = online->parameters();
  for (std::size_t k = 0; k < t.size(); ++k) t[k].add_(tau * (p[k] - t[k]));
}

}  // namespace

ReferenceLearner::ReferenceLearner(Learner& fast, ReferenceOptions options)
    : cfg_(fast.config()), options_(options),
      n_(static_cast<int>(fast.actor().shape().groups)),
      obs_dim_(static_cast<int>(fast.actor().shape().in)),
      act_dim_(static_cast<int>(fast.actor().shape().out)), agents_(n_) {
  for (int i = 0; i < n_; ++i) {
    auto& ag = agents_[i];
    ag.actor_pre = without_output_tanh(fast.actor(), i);
    ag.target_actor_pre = without_output_tanh(fast.target_actor(), i);
    ag.critic = unbatched_agent(fast.critic(), i);
    ag.target_critic = unbatched_agent(fast.target_critic(), i);
    ag.actor_adam = std::make_unique<torch::optim::Adam>(ag.actor_pre->parameters(),
                                                         adam_options(cfg_, cfg_.actor_lr));
    ag.critic_adam = std::make_unique<torch::optim::Adam>(ag.critic->parameters(),
                                                          adam_options(cfg_, cfg_.critic_lr));
    if (cfg_.base == BaseLearner::kMatd3) {
      ag.critic2 = unbatched_agent(fast.critic2(), i);
      ag.target_critic2 = unbatched_agent(fast.target_critic2(), i);
      ag.critic2_adam = std::make_unique<torch::optim::Adam>(ag.critic2->parameters(),
                                                             adam_options(cfg_, cfg_.critic_lr));
    }
  }
}

bool ReferenceLearner::update(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
                              Rng* noise_rng) {
  const int n = n_, O = obs_dim_, A = act_dim_;
  const std::int64_t B = cfg_.batch_size;
  TORCH_CHECK(static_cast<std::int64_t>(indices.size()) == n * B,
              "ReferenceLearner::update: expected ", n * B, " indices, got ", indices.size());
  const bool twin = cfg_.base == BaseLearner::kMatd3;
  // matd3 (TD3's delayed policy updates): the actors and the targets step on updates 0, d, 2d..
  const bool actor_step = !twin || updates_ % cfg_.policy_delay == 0;
  ++updates_;
  auto agent_columns = [](const torch::Tensor& x, int j, int width) {
    return x.slice(1, j * width, (j + 1) * width);
  };

  // matd3's target smoothing: eps = clip(N(0, sigma^2), -c, c) on each target action pi'_j(o'_j)
  // of each agent i's mini-batch, drawn in the order [j, i, b, c] as learner.cpp draws it
  torch::Tensor eps;  // [n_j, n_i, B, A]
  if (twin && cfg_.target_noise_sigma > 0) {
    if (!noise_rng)
      throw std::invalid_argument(
          "ReferenceLearner::update: matd3's target smoothing needs a noise generator");
    eps = torch::empty({n, n, B, A});
    const double c = cfg_.target_noise_clip;
    float* e = eps.data_ptr<float>();
    for (std::int64_t k = 0; k < eps.numel(); ++k)
      e[k] = static_cast<float>(std::clamp(cfg_.target_noise_sigma * noise_rng->normal(), -c, c));
  }

  // one Adam step of `net` on `loss`; the gradient clipped first, per agent and network
  auto step = [&](torch::nn::Sequential& net, torch::optim::Adam& adam, const torch::Tensor& loss,
                  torch::Tensor& kept_grad) {
    adam.zero_grad();
    loss.backward();
    if (cfg_.grad_clip_norm > 0)
      torch::nn::utils::clip_grad_norm_(net->parameters(), cfg_.grad_clip_norm);
    if (options_.keep_gradients) kept_grad = flat_grad(net);
    adam.step();
  };

  for (int i = 0; i < n; ++i) {
    auto& ag = agents_[i];
    // --- agent i's own mini-batch (Algorithm 1); each row holds every agent's values ---
    const std::vector<std::int64_t> rows(indices.begin() + i * B, indices.begin() + (i + 1) * B);
    const auto o = gather(buffer, rows, &ReplayBuffer::obs, n * O);
    const auto a = gather(buffer, rows, &ReplayBuffer::actions, n * A);
    const auto o2 = gather(buffer, rows, &ReplayBuffer::next_obs, n * O);
    const auto mu = gather(buffer, rows, &ReplayBuffer::mu_action, n * A);
    const auto mu2 = gather(buffer, rows, &ReplayBuffer::mu_next_action, n * A);
    auto r = torch::empty({B}), not_terminated = torch::empty({B});
    float *rp = r.data_ptr<float>(), *ntp = not_terminated.data_ptr<float>();
    for (std::int64_t b = 0; b < B; ++b) {
      rp[b] = buffer.rewards(rows[b])[i];
      // terminated: no bootstrap; truncated (a timeout) bootstraps like any other state (SPEC 4)
      ntp[b] = buffer.terminated(rows[b]) ? 0.0f : 1.0f;
    }

    // --- critic target, eq. 2 or y^SPA; y is a constant of the critic loss ---
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      // Q'_i(o', a'); matd3: the smaller of the twin target critics (clipped double-Q)
      auto target_q = [&](const std::vector<torch::Tensor>& next_actions) {
        const auto in = torch::cat({o2, torch::cat(next_actions, 1)}, 1);
        auto q = ag.target_critic->forward(in).squeeze(1);
        return twin ? torch::min(q, ag.target_critic2->forward(in).squeeze(1)) : q;
      };
      std::vector<torch::Tensor> next_actions;  // a'_j = pi'_j(o'_j), + eps under matd3
      for (int j = 0; j < n; ++j) {
        auto a2 = torch::tanh(agents_[j].target_actor_pre->forward(agent_columns(o2, j, O)));
        if (eps.defined()) a2 = into_box(a2 + eps[j][i], cfg_.angle_component.value_or(-1));
        next_actions.push_back(a2);
      }
      auto q_next = target_q(next_actions);
      if (cfg_.critic_target == CriticTarget::kSpa) {
        // max(Q'(o', pi'(o')), Q'(o', mu(o'_i), pi'_-i)); under matd3 the max of the two minima.
        // mu's action is not smoothed: it is a fixed controller, not the policy being learnt
        next_actions[i] = agent_columns(mu2, i, A);
        q_next = torch::max(q_next, target_q(next_actions));
      }
      y = r + cfg_.gamma * not_terminated * q_next;
    }

    // --- critic loss mean_b (Q_i(o, a) - y)^2, eq. 1; matd3: both critics on the same y ---
    const auto critic_in = torch::cat({o, a}, 1);
    step(ag.critic, *ag.critic_adam, (ag.critic->forward(critic_in).squeeze(1) - y).pow(2).mean(),
         ag.critic_grad);
    if (twin)
      step(ag.critic2, *ag.critic2_adam,
           (ag.critic2->forward(critic_in).squeeze(1) - y).pow(2).mean(), ag.critic2_grad);
    if (!actor_step) continue;

    // --- actor loss, eq. 3: -Q_pi, agent i's action from its actor, the others' from the buffer;
    // after agent i's critic step (SPEC 7), through the first critic only under matd3 ---
    const auto pre = ag.actor_pre->forward(agent_columns(o, i, O));
    const auto pi = torch::tanh(pre);
    auto actions = a.split(A, 1);
    actions[i] = pi;
    const auto q_pi = ag.critic->forward(torch::cat({o, torch::cat(actions, 1)}, 1)).squeeze(1);
    auto loss = -q_pi.mean();
    if (cfg_.actor_loss != ActorLoss::kMaddpg) {
      // + alpha_i mean_b[ |pi_i - mu(o_i)|^2 mask ], alpha_i = mean_b |Q_pi| (SPEC 7)
      auto alpha = q_pi.abs().mean();
      if (options_.detach_alpha) alpha = alpha.detach();
      const auto mu_own = agent_columns(mu, i, A);
      auto mask = torch::ones({B});  // naive: every sample is cloned
      if (cfg_.actor_loss == ActorLoss::kDac) {
        // clone only where the critic rates mu's action above the actor's: 1{Q_mu > Q_pi}
        torch::NoGradGuard no_grad;
        auto mu_actions = actions;
        if (cfg_.mu_reference == MuReference::kOwn) mu_actions[i] = mu_own;
        else mu_actions = mu.split(A, 1);  // the paper's literal a_j = mu(o_j) for every j
        const auto q_mu =
            ag.critic->forward(torch::cat({o, torch::cat(mu_actions, 1)}, 1)).squeeze(1);
        mask = (q_mu > q_pi.detach()).to(torch::kFloat32);
      }
      const int periodic = cfg_.angle_component.value_or(-1);
      loss = loss + alpha * (clone_distance(pi, mu_own, periodic) * mask).mean();
    }
    // OpenAI MADDPG's stabiliser (off by default): keeps the output tanh from saturating
    if (cfg_.preact_penalty > 0) loss = loss + cfg_.preact_penalty * pre.pow(2).mean();
    step(ag.actor_pre, *ag.actor_adam, loss, ag.actor_grad);
  }
  if (!actor_step) return false;

  // --- target networks, after every agent's steps (SPEC 7) ---
  torch::NoGradGuard no_grad;
  for (auto& ag : agents_) {
    soft_update(ag.target_actor_pre, ag.actor_pre, cfg_.tau);
    soft_update(ag.target_critic, ag.critic, cfg_.tau);
    if (twin) soft_update(ag.target_critic2, ag.critic2, cfg_.tau);
  }
  return true;
}

}  // namespace spa
