// MADDPG and SPA-MARL (SPEC section 7), all agents at once.
//
// Reading guide. Every tensor is agent-major: [n_agents, rows, features], agent i's mini-batch in
// row block i. An update is, for every agent: sample, critic target, critic loss and step, actor
// loss and step; then the soft update of all target networks. SPEC 7 orders each agent's critic
// step before its actor step. Running all critics first and then all actors is the same
// computation: agent i's critic step reads only the target networks and the buffer, and its
// actor step reads only its own critic, its own actor and the buffer (the other agents' actions
// come from the buffer), so no agent's step sees another agent's new parameters.
//
// The networks' layers own their backward passes (libspa/nn): each loss below is followed by its
// gradient with respect to the network output, which is all the chain rule needs from it.
// tests/learner_test.cpp checks the result against tests/reference_update.cpp (autograd on n
// separate torch networks), the plain statement of this update.
//
// learner.network = set changes the networks and nothing in the update: one actor and one
// critic for all agents (networks of one group: each agent's rows pass through the same
// weights, and the gradient is the mean of the agents'), and a critic row that holds agent i's
// own (o_i, a_i) and, per neighbour record of o_i, that record with the neighbour's action
// (mini_batch.hpp). The losses, targets and masks below are per agent as before.
//
// MATD3 (learner.base = matd3) changes three things and nothing else: a second critic per agent,
// trained on the same target, whose target network's minimum with the first's is the bootstrap
// value; noise on the target actors' actions in that target; and actor and target-network steps
// on every policy_delay-th update only. Under SPA's target the max is taken over the two minima:
//   y = r + gamma (1 - term) max( min_k Q'_k(o', pi'(o') + eps), min_k Q'_k(o', mu(o'_i), pi'_-i + eps) )
// (mu's own action is not smoothed: it is a fixed controller, not the policy being learnt). The
// actor's loss and DAC's mask read the first critic only, as TD3's actor does.

#include "spa/learn/learner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "spa/learn/action_box.hpp"

namespace spa {

namespace {

const LearnerConfig& validated(const LearnerConfig& cfg) {
  cfg.validate();
  return cfg;
}

nn::MlpShape mlp_shape(std::int64_t n, std::int64_t in, const std::vector<int>& hidden,
                       std::int64_t out, bool tanh_output) {
  return {n, in, {hidden.begin(), hidden.end()}, out, tanh_output, {}};
}

bool shared(const LearnerConfig& c) { return shared_networks(c); }

// the critic over a row of the mini-batch's layout; set: its records pooled by an encoder
nn::MlpShape critic_shape(const LearnerConfig& c, std::int64_t n, const MiniBatch& mb) {
  nn::MlpShape s = mlp_shape(shared(c) ? 1 : n, mb.critic_dim(), c.critic_hidden, 1, false);
  if (mb.set_layout())
    s.set = {mb.records, mb.record_size + mb.act_dim, mb.record_size - 1, {c.set_encoder.begin(), c.set_encoder.end()},
             c.network == NetworkKind::kAttention ? c.attention_heads : 0};
  return s;
}

Slice checked_set(const LearnerConfig& c, const Slice& neighbour_set) {
  if (shared(c) && neighbour_set.members < 1)
    throw std::invalid_argument(
        std::string("learner.network = ") + network_kind_name(c.network) +
        " needs observations with a set of neighbour records (an "
        "observation slice with members > 0): set env.neighbours = k");
  return shared(c) ? neighbour_set : Slice{};
}

AdamOptions adam(const LearnerConfig& c, double lr) {
  return {lr, c.adam_beta1, c.adam_beta2, c.adam_eps};
}

}  // namespace

Learner::Learner(const LearnerConfig& cfg, int num_agents, int obs_dim, int act_dim,
                 Rng& init_rng, const Slice& neighbour_set)
    : cfg_(validated(cfg)), n_(num_agents), obs_dim_(obs_dim), act_dim_(act_dim),
      batch_(cfg.batch_size), backend_(network_backend(cfg.backend)),
      actor_(backend_.network(mlp_shape(shared(cfg) ? 1 : n_, obs_dim, cfg.actor_hidden, act_dim, true))),
      actor_adam_(backend_.adam(*actor_, adam(cfg, cfg.actor_lr))),
      batch_in_(n_, obs_dim, act_dim, batch_, cfg.critic_target == CriticTarget::kSpa ? 2 : 1,
                evaluates_q_mu() ? 2 : 1,
                evaluates_q_mu() && cfg.mu_reference == MuReference::kAll,
                checked_set(cfg, neighbour_set)) {
  const std::int64_t n = n_, B = batch_;
  actor_->reset_parameters(init_rng);
  // matd3's second critic is drawn after the first, so maddpg's initial weights are unchanged
  for (int k = 0; k < (twin_critics() ? 2 : 1); ++k) {
    Critic c;
    c.net = backend_.network(critic_shape(cfg, n, batch_in_));
    c.net->reset_parameters(init_rng);
    c.adam = backend_.adam(*c.net, adam(cfg, cfg.critic_lr));
    c.tape = c.net->make_tape();
    c.target_tape = c.net->make_tape();
    c.actor_tape = c.net->make_tape();
    critics_.push_back(std::move(c));
  }
  // target networks start as copies of the online ones
  target_actor_ = actor_->clone();
  for (auto& c : critics_) c.target = c.net->clone();
  target_actor_tape_ = actor_->make_tape();
  actor_tape_ = actor_->make_tape();
  act_tape_ = actor_->make_tape();
  act_in_.resize(n, 1, obs_dim);
  grad_q_.resize(n, B, 1);
  grad_q_pi_.resize(n, B, 1);  // d(-mean_b Q_pi)/dQ_pi, the same for every update
  std::fill(grad_q_pi_.data.begin(), grad_q_pi_.data.end(), -1.0f / static_cast<float>(B));
  grad_actor_pre_.resize(n, B, act_dim);
}

UpdateStats Learner::update(const ReplayBuffer& buffer, Rng& sample_rng) {
  // --- sample: each agent its own mini-batch (Algorithm 1) ---
  buffer.sample_indices(sample_rng, static_cast<int>(batch_), indices_);
  return update(buffer, indices_, &sample_rng);
}

UpdateStats Learner::update(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
                            Rng* noise_rng) {
  if (static_cast<std::int64_t>(indices.size()) != n_ * batch_)
    throw std::invalid_argument("Learner::update: expected " + std::to_string(n_ * batch_) +
                                " indices, got " + std::to_string(indices.size()));
  if (buffer.num_agents() != n_ || buffer.obs_dim() != obs_dim_ || buffer.act_dim() != act_dim_ ||
      (batch_in_.set_layout() && buffer.neighbours() != batch_in_.records))
    throw std::invalid_argument("Learner::update: buffer shapes differ from the learner's");
  UpdateStats stats;
  batch_in_.gather(buffer, indices);
  update_critics(noise_rng, stats);
  // matd3: the actor and every target network step on updates 0, d, 2d, ... only
  const bool actor_step = !twin_critics() || updates_ % cfg_.policy_delay == 0;
  ++updates_;
  if (!actor_step) {
    const double critic_loss = stats.critic_loss;
    stats = last_actor_stats_;
    stats.critic_loss = critic_loss;
    stats.actor_updated = false;
    return stats;
  }
  update_actors(stats);
  if (twin_critics()) last_actor_stats_ = stats;

  // --- target networks: theta' <- tau theta + (1 - tau) theta' ---
  auto soft = [&](nn::Network& target, const nn::Network& online) {
    soft_update(target.params().values(), online.params().values(), online.params().size(),
                cfg_.tau);
  };
  soft(*target_actor_, *actor_);
  for (auto& c : critics_) soft(*c.target, *c.net);
  return stats;
}

const float* Learner::smooth_target_actions(const nn::Tensor3& next_actions, Rng& rng) {
  // eps = clip(N(0, sigma^2), -c, c) on every component of every pi'_j(o'_j), then back into
  // the box (the angle wraps), in the target actor's output order
  const std::int64_t count = next_actions.size();
  next_actions_.resize(count);
  trace_.target_noise.resize(count);
  const double c = cfg_.target_noise_clip;
  for (std::int64_t k = 0; k < count; ++k) {
    const double eps = std::clamp(cfg_.target_noise_sigma * rng.normal(), -c, c);
    trace_.target_noise[k] = static_cast<float>(eps);
    next_actions_[k] = static_cast<float>(to_box(static_cast<double>(next_actions.data[k]) + eps,
                                                 k % act_dim_ == cfg_.angle_component));
  }
  return next_actions_.data();
}

void Learner::update_critics(Rng* noise_rng, UpdateStats& stats) {
  MiniBatch& mb = batch_in_;
  const std::int64_t n = n_, B = batch_;
  const bool spa_target = cfg_.critic_target == CriticTarget::kSpa;
  nn::Tensor3& next_in = mb.next_critic_in;  // [n, R, D]: R = B, or 2 B for SPA's two candidates
  const std::int64_t R = next_in.rows;

  // --- critic target: a'_j = pi'_j(o'_j) for every agent j agent i's rows hold ---
  const nn::Tensor3& pi_next = target_actor_->evaluate(mb.target_actor_in, *target_actor_tape_);
  const float* next_a = pi_next.data.data();
  if (twin_critics() && cfg_.target_noise_sigma > 0) {
    if (!noise_rng)
      throw std::invalid_argument("Learner::update: matd3's target smoothing needs a noise generator");
    next_a = smooth_target_actions(pi_next, *noise_rng);
  }
  mb.put_next_actions(next_a, next_in);
  // SPA-MARL: the second half replaces agent i's own action by mu(o'_i); a'_{j!=i} = pi'_j
  if (spa_target)
    for (std::int64_t i = 0; i < n; ++i)
      for (std::int64_t b = 0; b < B; ++b)
        mb.put_own_action(next_in, i, B + b, mb.mu_next_own.row(i, b));
  // Q'_i [n, R, 1]; matd3: the smaller of the two target critics, row by row
  std::vector<const float*> q_next;
  for (auto& c : critics_) q_next.push_back(c.target->evaluate(next_in, *c.target_tape).data.data());
  auto q_target = [&](std::int64_t row) {
    return q_next.size() == 2 ? std::min(q_next[0][row], q_next[1][row]) : q_next[0][row];
  };

  // y_i = r_i + gamma (1 - terminated) Q'_i;  SPA: Q'_i = max(Q'_i(pi'), Q'_i(mu_i, pi'_-i))
  trace_.target.resize(n * B);
  const auto gamma = static_cast<float>(cfg_.gamma);
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t b = 0; b < B; ++b) {
      float q = q_target(i * R + b);
      if (spa_target) q = std::max(q, q_target(i * R + B + b));
      trace_.target[i * B + b] = mb.reward[i * B + b] + gamma * mb.not_terminated[i * B + b] * q;
    }
  }

  // --- critic loss: mean_b (Q_i(o, a) - y_i)^2;  dL/dQ = 2 (Q - y) / B; matd3: each critic ---
  double loss_sum = 0.0;
  for (std::size_t k = 0; k < critics_.size(); ++k) {
    Critic& c = critics_[k];
    const float* q = c.net->forward(mb.critic_in, *c.tape).data.data();  // [n, B, 1]
    if (k == 0) trace_.q.assign(q, q + n * B);
    double loss = 0.0;
    for (std::int64_t e = 0; e < n * B; ++e) {
      const float diff = q[e] - trace_.target[e];
      loss += static_cast<double>(diff) * diff;
      grad_q_.data[e] = 2.0f * diff / static_cast<float>(B);
    }
    c.net->backward(*c.tape, grad_q_, /*param_grads=*/true, /*input_grad=*/false);
    auto& p = c.net->params();
    p.average_shared_grads(n);
    if (cfg_.grad_clip_norm > 0)
      clip_grad_norm_per_agent(p.grads(), p.segments(), static_cast<int>(p.groups()), cfg_.grad_clip_norm);
    c.adam->step(p.values(), p.grads());
    loss_sum += loss / static_cast<double>(n * B);
  }
  stats.critic_loss = loss_sum / static_cast<double>(critics_.size());
}

void Learner::update_actors(UpdateStats& stats) {
  const std::int64_t n = n_, B = batch_, A = act_dim_;
  const bool dac = cfg_.actor_loss == ActorLoss::kDac;
  const bool clone = cfg_.actor_loss != ActorLoss::kMaddpg;
  // the Q_mu half: DAC's mask needs it; log_q_mu evaluates it for train.csv alone, and as the
  // backward below reads only half 0's rows it changes no gradient
  const bool mu_half = evaluates_q_mu();

  // --- actor: pi_i(o_i) [n, B, A], then Q_pi (and Q_mu) through the first critic ---
  const nn::Tensor3& pi = actor_->forward(batch_in_.actor_in, *actor_tape_);
  put_actor_critic_input(pi, mu_half);
  Critic& critic = critics_[0];  // matd3's actor reads the first critic, as TD3's does
  const nn::Tensor3& q = critic.net->forward(batch_in_.actor_q_in, *critic.actor_tape);  // [n, halves B, 1]
  const QSums sums = read_q(q, clone, dac, mu_half);

  // --- actor loss: -mean_b Q_pi + alpha_i mean_b[ |pi_i - mu|^2 mask ] + c mean(pre^2) ---
  // dL/da_i of the first term, through the critic: backward of dL/dQ_pi = -1/B on half 0
  const nn::Tensor3& g_in = *critic.net->backward(*critic.actor_tape, grad_q_pi_,
                                                  /*param_grads=*/false, /*input_grad=*/true);
  const ActorLossSums loss = actor_pre_grad(pi, g_in, clone);
  actor_->backward(*actor_tape_, grad_actor_pre_, /*param_grads=*/true, /*input_grad=*/false,
                   /*grad_is_pre=*/true);
  auto& p = actor_->params();
  p.average_shared_grads(n);
  const int agents = static_cast<int>(p.groups());
  stats.actor_grad_norm = cfg_.grad_clip_norm > 0
                              ? clip_grad_norm_per_agent(p.grads(), p.segments(), agents, cfg_.grad_clip_norm)
                              : mean_grad_norm_per_agent(p.grads(), p.segments(), agents);
  actor_adam_->step(p.values(), p.grads());

  const double per_agent = 1.0 / static_cast<double>(n);
  double alpha_mean = 0.0;
  for (double a : trace_.alpha) alpha_mean += a * per_agent;
  stats.q_mean = sums.q / static_cast<double>(n * B);
  stats.q_mu_mean = mu_half ? sums.q_mu / static_cast<double>(n * B)
                            : std::numeric_limits<double>::quiet_NaN();
  stats.alpha = alpha_mean;
  stats.clone_fraction = sums.mask / static_cast<double>(n * B);
  stats.actor_loss = -stats.q_mean + loss.clone * per_agent +
                     cfg_.preact_penalty * loss.preact / static_cast<double>(n * B * A);
}

void Learner::put_actor_critic_input(const nn::Tensor3& pi, bool mu_half) {
  MiniBatch& mb = batch_in_;
  const std::int64_t n = n_, B = batch_;
  // critic inputs [n, halves B, D]: (o, a) from the buffer; half 0 puts pi_i(o_i) in agent i's
  // slot (Q_pi); the DAC half puts mu there (Q_mu), or mu(o_j) in every slot (mu_reference all)
  nn::Tensor3& q_in = mb.actor_q_in;
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t half = 0; half * B < q_in.rows; ++half) nn::set_rows(q_in, i, half * B, mb.critic_in);
    for (std::int64_t b = 0; b < B; ++b) {
      mb.put_own_action(q_in, i, b, pi.row(i, b));
      if (!mu_half) continue;
      if (cfg_.mu_reference == MuReference::kOwn)
        mb.put_own_action(q_in, i, B + b, mb.mu_own.row(i, b));
      else
        mb.put_mu_of_every_agent(q_in, i, B + b, b);
    }
  }
}

Learner::QSums Learner::read_q(const nn::Tensor3& q, bool clone, bool dac, bool mu_half) {
  const std::int64_t n = n_, B = batch_;
  // alpha_i = mean_b |Q_pi|, a number (detached: no gradient flows through it);
  // the DAC mask clones only where the critic rates mu's action above the actor's
  trace_.q_pi.resize(n * B);
  trace_.q_mu.assign(mu_half ? n * B : 0, 0.0f);
  trace_.mask.resize(n * B);
  trace_.alpha.assign(n, 0.0);
  QSums sums;
  for (std::int64_t i = 0; i < n; ++i) {
    double abs_sum = 0.0;
    for (std::int64_t b = 0; b < B; ++b) {
      const float q_pi = q.at(i, b, 0);
      trace_.q_pi[i * B + b] = q_pi;
      abs_sum += std::fabs(q_pi);
      sums.q += q_pi;
      float m = clone ? 1.0f : 0.0f;
      if (mu_half) {
        const float q_mu = q.at(i, B + b, 0);
        trace_.q_mu[i * B + b] = q_mu;
        sums.q_mu += q_mu;
        if (dac) m = q_mu > q_pi ? 1.0f : 0.0f;
      }
      trace_.mask[i * B + b] = m;
      sums.mask += m;
    }
    if (clone) trace_.alpha[i] = abs_sum / static_cast<double>(B);
  }
  return sums;
}

Learner::ActorLossSums Learner::actor_pre_grad(const nn::Tensor3& pi, const nn::Tensor3& g_in, bool clone) {
  const MiniBatch& mb = batch_in_;
  const std::int64_t n = n_, B = batch_, A = act_dim_;
  const nn::Tensor3& pre = actor_->pre_output(*actor_tape_);
  const double inv_b = 1.0 / static_cast<double>(B);
  const double preact_scale = 2.0 * cfg_.preact_penalty / static_cast<double>(B * A);
  ActorLossSums sums;
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t b = 0; b < B; ++b) {
      const double alpha_m = trace_.alpha[i] * trace_.mask[i * B + b];
      for (std::int64_t c = 0; c < A; ++c) {
        const double u = pi.at(i, b, c), z = pre.at(i, b, c);
        double g = g_in.at(i, b, mb.own_action_col(i) + c);
        if (clone) {
          // the distance in the box; the angle's difference wraps modulo 2 (d/dpi of it is 1)
          const double diff = box_difference(u, mb.mu_own.at(i, b, c), c == cfg_.angle_component);
          sums.clone += alpha_m * diff * diff * inv_b;
          g += alpha_m * 2.0 * diff * inv_b;
        }
        sums.preact += z * z;
        // through the output tanh, plus the optional pre-tanh penalty
        grad_actor_pre_.at(i, b, c) = static_cast<float>(g * (1.0 - u * u) + preact_scale * z);
      }
    }
  }
  return sums;
}

void Learner::act(const AgentArray& observations, AgentArray& actions) {
  // observations [n, O] -> actions [n, A]
  if (observations.rows() != n_ || observations.cols() != obs_dim_)
    throw std::invalid_argument("Learner::act: expected observations [" + std::to_string(n_) + ", " +
                                std::to_string(obs_dim_) + "], got [" + std::to_string(observations.rows()) +
                                ", " + std::to_string(observations.cols()) + "]");
  std::copy_n(observations.data(), n_ * obs_dim_, act_in_.data.begin());
  const nn::Tensor3& out = actor_->evaluate(act_in_, *act_tape_);
  actions.resize(n_, act_dim_);
  std::copy_n(out.data.begin(), n_ * act_dim_, actions.data());
}

}  // namespace spa
