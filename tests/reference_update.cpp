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

#include "spa/learn/learner.hpp"
#include "nn_torch.hpp"

namespace spa {

namespace {

torch::optim::AdamOptions adam_options(const LearnerConfig& cfg, double lr) {
  return torch::optim::AdamOptions(lr).betas({cfg.adam_beta1, cfg.adam_beta2}).eps(cfg.adam_eps);
}

torch::nn::Sequential without_output_tanh(nn::Network& net, int agent) {
  return test::unbatched_agent(net, agent, /*output_tanh=*/false);
}

torch::nn::Sequential unbatched_agent(nn::Network& net, int agent) {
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

// --- learner.network = set -------------------------------------------------------------------
// One actor and one critic for every agent. The critic of agent i reads (o_i, a_i) and, for each
// neighbour record s of o_i, the record and the action of the agent in it (the buffer's
// neighbour ids), through an encoder mean-pooled over the records present. Each loss is the mean
// over the agents of agent i's loss of SPEC 7; one autograd backward and one Adam step per
// network.

namespace {

// the records of o_i [B, k, S]: its neighbour slice, S values each (the presence flag last)
torch::Tensor records_of(const torch::Tensor& o_i, int offset, int k, int S) {
  return o_i.slice(1, offset, offset + k * S).reshape({o_i.size(0), k, S});
}

// the neighbour ids [B, k] of agent i in the mini-batch's rows
torch::Tensor ids_of(const ReplayBuffer& buffer, const std::vector<std::int64_t>& rows, int i,
                     const std::int8_t* (ReplayBuffer::*field)(std::int64_t) const) {
  const int k = buffer.neighbours();
  auto out = torch::empty({static_cast<std::int64_t>(rows.size()), k}, torch::kInt64);
  auto* p = out.data_ptr<std::int64_t>();
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int s = 0; s < k; ++s) p[r * k + s] = ((buffer.*field)(rows[r]))[i * k + s];
  return out;
}

// the actions [B, k, A] of the agents in the records: all [B, n, A] gathered by ids, zero where
// a record is padding (id -1)
torch::Tensor actions_by_ids(const torch::Tensor& all, const torch::Tensor& ids) {
  const auto present = (ids >= 0).to(torch::kFloat32).unsqueeze(2);
  const auto index = ids.clamp_min(0).unsqueeze(2).expand({-1, -1, all.size(2)});
  return all.gather(1, index) * present;
}

// Q = head(o_i, a_i, mean over the present records of encoder(record, its agent's action))
torch::Tensor set_q(torch::nn::Sequential& encoder, torch::nn::Sequential& head,
                    const torch::Tensor& o_i, const torch::Tensor& a_i,
                    const torch::Tensor& records, const torch::Tensor& record_actions) {
  const auto B = records.size(0), k = records.size(1);
  const auto present = records.select(2, records.size(2) - 1);  // [B, k]
  const auto phi = encoder->forward(torch::cat({records, record_actions}, 2).reshape({B * k, -1}))
                       .reshape({B, k, -1});
  const auto pooled = (phi * present.unsqueeze(2)).sum(1) / present.sum(1, true).clamp_min(1);
  return head->forward(torch::cat({o_i, a_i, pooled}, 1)).squeeze(1);
}

std::vector<torch::Tensor> parameters_of(torch::nn::Sequential& a, torch::nn::Sequential& b) {
  auto p = a->parameters();
  for (auto& q : b->parameters()) p.push_back(q);
  return p;
}

}  // namespace

ReferenceSetLearner::ReferenceSetLearner(Learner& fast, ReferenceOptions options)
    : cfg_(fast.config()), options_(options), n_(static_cast<int>(fast.mini_batch().agents)),
      obs_dim_(static_cast<int>(fast.actor().shape().in)),
      act_dim_(static_cast<int>(fast.actor().shape().out)),
      k_(static_cast<int>(fast.mini_batch().records)), S_(static_cast<int>(fast.mini_batch().record_size)),
      offset_(static_cast<int>(fast.mini_batch().set_offset)) {
  if (!fast.shared_networks())
    throw std::invalid_argument("ReferenceSetLearner: the learner's network is not the set network");
  auto& s = nets_;
  s.actor_pre = without_output_tanh(fast.actor(), 0);
  s.target_actor_pre = without_output_tanh(fast.target_actor(), 0);
  auto split = [](nn::Network& net, torch::nn::Sequential& encoder, torch::nn::Sequential& head) {
    encoder = test::unbatched_stack(net, 0, "encoder.", static_cast<int>(net.shape().set.encoder.size()), true);
    head = test::unbatched_stack(net, 0, "", static_cast<int>(net.num_layers()), false);
  };
  split(fast.critic(), s.encoder, s.head);
  split(fast.target_critic(), s.target_encoder, s.target_head);
  s.actor_adam = std::make_unique<torch::optim::Adam>(s.actor_pre->parameters(),
                                                      adam_options(cfg_, cfg_.actor_lr));
  s.critic_adam = std::make_unique<torch::optim::Adam>(parameters_of(s.encoder, s.head),
                                                       adam_options(cfg_, cfg_.critic_lr));
  if (cfg_.base == BaseLearner::kMatd3) {
    split(fast.critic2(), s.encoder2, s.head2);
    split(fast.target_critic2(), s.target_encoder2, s.target_head2);
    s.critic2_adam = std::make_unique<torch::optim::Adam>(parameters_of(s.encoder2, s.head2),
                                                          adam_options(cfg_, cfg_.critic_lr));
  }
}

bool ReferenceSetLearner::update(const ReplayBuffer& buffer,
                                 const std::vector<std::int64_t>& indices, Rng* noise_rng) {
  const int n = n_, O = obs_dim_, A = act_dim_, k = k_, S = S_;
  const std::int64_t B = cfg_.batch_size;
  TORCH_CHECK(static_cast<std::int64_t>(indices.size()) == n * B,
              "ReferenceSetLearner::update: expected ", n * B, " indices, got ", indices.size());
  TORCH_CHECK(buffer.neighbours() == k, "ReferenceSetLearner::update: the buffer keeps ",
              buffer.neighbours(), " neighbour ids, the critic reads ", k);
  auto& s = nets_;
  const bool twin = cfg_.base == BaseLearner::kMatd3;
  const bool actor_step = !twin || updates_ % cfg_.policy_delay == 0;
  ++updates_;
  const int periodic = cfg_.angle_component.value_or(-1);

  // matd3's smoothing noise, [n_i, B, 1 + k, A]: on agent i's own target action (slot 0) and on
  // each record's agent's (slot 1 + s), drawn in that order as learner.cpp draws it
  torch::Tensor eps;
  if (twin && cfg_.target_noise_sigma > 0) {
    if (!noise_rng)
      throw std::invalid_argument(
          "ReferenceSetLearner::update: matd3's target smoothing needs a noise generator");
    eps = torch::empty({n, B, 1 + k, A});
    const double c = cfg_.target_noise_clip;
    float* e = eps.data_ptr<float>();
    for (std::int64_t q = 0; q < eps.numel(); ++q)
      e[q] = static_cast<float>(std::clamp(cfg_.target_noise_sigma * noise_rng->normal(), -c, c));
  }
  auto step = [&](torch::optim::Adam& adam, std::vector<torch::Tensor> params,
                  const torch::Tensor& loss, torch::Tensor& kept_grad) {
    adam.zero_grad();
    loss.backward();
    if (cfg_.grad_clip_norm > 0) torch::nn::utils::clip_grad_norm_(params, cfg_.grad_clip_norm);
    if (options_.keep_gradients) {
      std::vector<torch::Tensor> g;
      for (auto& p : params) g.push_back(p.grad().flatten());
      kept_grad = torch::cat(g);
    }
    adam.step();
  };

  // agent i's mini-batch: its own rows, its observation and records, its neighbours' ids
  struct Batch {
    torch::Tensor o2, o_i, o2_i, records, records2, ids, ids2, a, mu, mu2, r, not_terminated;
  };
  std::vector<Batch> batches(n);
  for (int i = 0; i < n; ++i) {
    Batch& m = batches[i];
    const std::vector<std::int64_t> rows(indices.begin() + i * B, indices.begin() + (i + 1) * B);
    const auto o = gather(buffer, rows, &ReplayBuffer::obs, n * O);
    m.o2 = gather(buffer, rows, &ReplayBuffer::next_obs, n * O);
    m.o_i = o.slice(1, i * O, (i + 1) * O);
    m.o2_i = m.o2.slice(1, i * O, (i + 1) * O);
    m.records = records_of(m.o_i, offset_, k, S);
    m.records2 = records_of(m.o2_i, offset_, k, S);
    m.ids = ids_of(buffer, rows, i, &ReplayBuffer::neighbour_ids);
    m.ids2 = ids_of(buffer, rows, i, &ReplayBuffer::next_neighbour_ids);
    m.a = gather(buffer, rows, &ReplayBuffer::actions, n * A).reshape({B, n, A});
    m.mu = gather(buffer, rows, &ReplayBuffer::mu_action, n * A).reshape({B, n, A});
    m.mu2 = gather(buffer, rows, &ReplayBuffer::mu_next_action, n * A).reshape({B, n, A});
    m.r = torch::empty({B});
    m.not_terminated = torch::empty({B});
    for (std::int64_t b = 0; b < B; ++b) {
      m.r.data_ptr<float>()[b] = buffer.rewards(rows[b])[i];
      m.not_terminated.data_ptr<float>()[b] = buffer.terminated(rows[b]) ? 0.0f : 1.0f;
    }
  }

  // --- critic targets y_i, constants of the critic loss ---
  std::vector<torch::Tensor> y(n);
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < n; ++i) {
      const Batch& m = batches[i];
      // pi'(o'_j) of every agent j of these rows, then agent i's own and its records' agents'
      std::vector<torch::Tensor> next;
      for (int j = 0; j < n; ++j)
        next.push_back(torch::tanh(s.target_actor_pre->forward(m.o2.slice(1, j * O, (j + 1) * O))));
      const auto all_next = torch::stack(next, 1);  // [B, n, A]
      auto own = all_next.select(1, i);
      auto rec = actions_by_ids(all_next, m.ids2);
      if (eps.defined()) {
        own = into_box(own + eps[i].select(1, 0), periodic);
        const auto present = (m.ids2 >= 0).to(torch::kFloat32).unsqueeze(2);
        rec = into_box((rec + eps[i].slice(1, 1, 1 + k)).reshape({B * k, A}), periodic)
                  .reshape({B, k, A}) * present;
      }
      auto target_q = [&](const torch::Tensor& own_action) {
        auto q = set_q(s.target_encoder, s.target_head, m.o2_i, own_action, m.records2, rec);
        return twin ? torch::min(q, set_q(s.target_encoder2, s.target_head2, m.o2_i, own_action,
                                          m.records2, rec))
                    : q;
      };
      auto q_next = target_q(own);
      // SPA: max with mu(o'_i) in agent i's own slot (not smoothed), the records' as before
      if (cfg_.critic_target == CriticTarget::kSpa) q_next = torch::max(q_next, target_q(m.mu2.select(1, i)));
      y[i] = m.r + cfg_.gamma * m.not_terminated * q_next;
    }
  }

  // --- critic loss: the mean over agents of mean_b (Q_i(o, a) - y_i)^2 ---
  auto critic_loss = [&](torch::nn::Sequential& encoder, torch::nn::Sequential& head) {
    torch::Tensor loss = torch::zeros({});
    for (int i = 0; i < n; ++i) {
      const Batch& m = batches[i];
      const auto q = set_q(encoder, head, m.o_i, m.a.select(1, i), m.records, actions_by_ids(m.a, m.ids));
      loss = loss + (q - y[i]).pow(2).mean();
    }
    return loss / n;
  };
  step(*s.critic_adam, parameters_of(s.encoder, s.head), critic_loss(s.encoder, s.head), s.critic_grad);
  if (twin)
    step(*s.critic2_adam, parameters_of(s.encoder2, s.head2), critic_loss(s.encoder2, s.head2),
         s.critic2_grad);
  if (!actor_step) return false;

  // --- actor loss: the mean over agents of L_i (SPEC 7), through the first critic ---
  torch::Tensor loss = torch::zeros({});
  for (int i = 0; i < n; ++i) {
    const Batch& m = batches[i];
    const auto pre = s.actor_pre->forward(m.o_i);
    const auto pi = torch::tanh(pre);
    const auto others = actions_by_ids(m.a, m.ids);
    const auto q_pi = set_q(s.encoder, s.head, m.o_i, pi, m.records, others);
    auto loss_i = -q_pi.mean();
    if (cfg_.actor_loss != ActorLoss::kMaddpg) {
      auto alpha = q_pi.abs().mean();
      if (options_.detach_alpha) alpha = alpha.detach();
      const auto mu_own = m.mu.select(1, i);
      auto mask = torch::ones({B});
      if (cfg_.actor_loss == ActorLoss::kDac) {
        torch::NoGradGuard no_grad;
        const auto mu_records = cfg_.mu_reference == MuReference::kOwn ? others : actions_by_ids(m.mu, m.ids);
        const auto q_mu = set_q(s.encoder, s.head, m.o_i, mu_own, m.records, mu_records);
        mask = (q_mu > q_pi.detach()).to(torch::kFloat32);
      }
      loss_i = loss_i + alpha * (clone_distance(pi, mu_own, periodic) * mask).mean();
    }
    if (cfg_.preact_penalty > 0) loss_i = loss_i + cfg_.preact_penalty * pre.pow(2).mean();
    loss = loss + loss_i;
  }
  step(*s.actor_adam, s.actor_pre->parameters(), loss / n, s.actor_grad);

  // --- target networks ---
  torch::NoGradGuard no_grad;
  soft_update(s.target_actor_pre, s.actor_pre, cfg_.tau);
  soft_update(s.target_encoder, s.encoder, cfg_.tau);
  soft_update(s.target_head, s.head, cfg_.tau);
  if (twin) {
    soft_update(s.target_encoder2, s.encoder2, cfg_.tau);
    soft_update(s.target_head2, s.head2, cfg_.tau);
  }
  return true;
}

}  // namespace spa
