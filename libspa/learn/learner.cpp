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
// The backward passes are written out (BatchedMlp::backward): each loss below is followed by its
// gradient with respect to the network output, which is all the chain rule needs from it.
// tests/learner_test.cpp checks the result against reference_update.cpp (autograd on n separate
// networks), the plain statement of this update.
//
// MATD3 (learner.base = matd3) changes three things and nothing else: a second critic per agent,
// trained on the same target, whose target network's minimum with the first's is the bootstrap
// value; noise on the target actors' actions in that target; and actor and target-network steps
// on every policy_delay-th update only. Under SPA's target the max is taken over the two minima:
//   y = r + gamma (1 - term) max( min_k Q'_k(o', pi'(o') + eps), min_k Q'_k(o', mu(o'_i), pi'_-i + eps) )
// (mu's own action is not smoothed: it is a fixed controller, not the policy being learnt). The
// actor's loss and DAC's mask read the first critic only, as TD3's actor does.

#include "learn/learner.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "learn/action_box.hpp"

namespace spa {

namespace {

std::vector<std::int64_t> widths(const std::vector<int>& v) { return {v.begin(), v.end()}; }

const LearnerConfig& validated(const LearnerConfig& cfg) {
  cfg.validate();
  return cfg;
}

void save_floats(CheckpointWriter& out, const std::string& name, const float* p, std::int64_t n) {
  out.put(name, p, static_cast<std::size_t>(n) * sizeof(float));
}

void load_floats(const CheckpointReader& in, const std::string& name, float* p, std::int64_t n) {
  in.get(name, p, static_cast<std::size_t>(n) * sizeof(float));
}

}  // namespace

Learner::Learner(const LearnerConfig& cfg, int num_agents, int obs_dim, int act_dim,
                 Rng& init_rng)
    : cfg_(validated(cfg)), n_(num_agents), obs_dim_(obs_dim), act_dim_(act_dim),
      batch_(cfg.batch_size),
      actor_(BatchedMlpOptions(num_agents, obs_dim, widths(cfg.actor_hidden), act_dim)
                 .tanh_output(true)),
      critic_(BatchedMlpOptions(num_agents, num_agents * (obs_dim + act_dim),
                                widths(cfg.critic_hidden), 1)),
      target_actor_(nullptr), target_critic_(nullptr), critic2_(nullptr), target_critic2_(nullptr),
      actor_adam_(actor_->flat().numel(),
                  {cfg.actor_lr, cfg.adam_beta1, cfg.adam_beta2, cfg.adam_eps}),
      critic_adam_(critic_->flat().numel(),
                   {cfg.critic_lr, cfg.adam_beta1, cfg.adam_beta2, cfg.adam_eps}) {
  actor_->reset_parameters(init_rng);
  critic_->reset_parameters(init_rng);
  // target networks start as copies of the online ones
  target_actor_ = copy_of(actor_);
  target_critic_ = copy_of(critic_);
  if (twin_critics()) {
    // drawn after the first critic, so maddpg's initial weights are those of before matd3
    critic2_ = copy_of(critic_);
    critic2_->reset_parameters(init_rng);
    target_critic2_ = copy_of(critic2_);
    critic2_adam_ = std::make_unique<FlatAdam>(
        critic2_->flat().numel(),
        AdamOptions{cfg.critic_lr, cfg.adam_beta1, cfg.adam_beta2, cfg.adam_eps});
  }

  const std::int64_t n = n_, B = batch_, O = obs_dim_, A = act_dim_, D = n * (O + A);
  const std::int64_t next_rows = cfg_.critic_target == CriticTarget::kSpa ? 2 * B : B;
  const std::int64_t actor_rows = evaluates_q_mu() ? 2 * B : B;
  critic_in_ = torch::zeros({n, B, D});
  actor_in_ = torch::zeros({n, B, O});
  target_actor_in_ = torch::zeros({n, n * B, O});
  next_critic_in_ = torch::zeros({n, next_rows, D});
  actor_q_in_ = torch::zeros({n, actor_rows, D});
  grad_q_ = torch::zeros({n, B, 1});
  // d(-mean_b Q_pi)/dQ_pi, the same for every update
  grad_q_pi_ = torch::full({n, B, 1}, -1.0 / static_cast<double>(B));
  grad_actor_pre_ = torch::zeros({n, B, A});
  act_in_ = torch::zeros({n, 1, O});
  reward_.resize(n * B);
  not_terminated_.resize(n * B);
  mu_own_.resize(n * B * A);
}

UpdateStats Learner::update(const ReplayBuffer& buffer, Rng& sample_rng) {
  // --- sample: each agent its own mini-batch (Algorithm 1) ---
  buffer.sample_indices(sample_rng, static_cast<int>(batch_), indices_);
  return update(buffer, indices_, &sample_rng);
}

UpdateStats Learner::update(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
                            Rng* noise_rng) {
  TORCH_CHECK(static_cast<std::int64_t>(indices.size()) == n_ * batch_,
              "Learner::update: expected ", n_ * batch_, " indices, got ", indices.size());
  TORCH_CHECK(buffer.num_agents() == n_ && buffer.obs_dim() == obs_dim_ &&
                  buffer.act_dim() == act_dim_,
              "Learner::update: buffer shapes differ from the learner's");
  // no autograd anywhere: the gradients are computed by hand
  c10::InferenceMode inference;
  UpdateStats stats;
  gather_batch(buffer, indices);
  update_critics(buffer, indices, noise_rng, stats);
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
  update_actors(buffer, indices, stats);
  if (twin_critics()) last_actor_stats_ = stats;

  // --- target networks: theta' <- tau theta + (1 - tau) theta' ---
  soft_update(target_actor_->flat().data_ptr<float>(), actor_->flat().data_ptr<float>(),
              actor_->flat().numel(), cfg_.tau);
  soft_update(target_critic_->flat().data_ptr<float>(), critic_->flat().data_ptr<float>(),
              critic_->flat().numel(), cfg_.tau);
  if (twin_critics())
    soft_update(target_critic2_->flat().data_ptr<float>(), critic2_->flat().data_ptr<float>(),
                critic2_->flat().numel(), cfg_.tau);
  return stats;
}

void Learner::smooth_target_actions(const torch::Tensor& next_actions, Rng& rng) {
  // eps = clip(N(0, sigma^2), -c, c) on every component of every pi'_j(o'_j), then back into
  // the box (the angle wraps), in the target actor's output order
  const std::int64_t count = next_actions.numel(), A = act_dim_;
  const float* a = next_actions.data_ptr<float>();
  next_actions_.resize(count);
  trace_.target_noise.resize(count);
  const double c = cfg_.target_noise_clip;
  for (std::int64_t k = 0; k < count; ++k) {
    const double eps = std::clamp(cfg_.target_noise_sigma * rng.normal(), -c, c);
    trace_.target_noise[k] = static_cast<float>(eps);
    next_actions_[k] = static_cast<float>(
        to_box(static_cast<double>(a[k]) + eps, k % A == cfg_.angle_component));
  }
}

void Learner::gather_batch(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices) {
  // critic_in_       [n, B, D]      (o, a) of agent i's samples, D = n (obs + act)
  // actor_in_        [n, B, O]      o_i of agent i's samples
  // target_actor_in_ [n, n B, O]    row j: o'_j of every agent's samples (agent i's at i B)
  // next_critic_in_  [n, R, D]      o' of agent i's samples, in each half (R = B or 2 B)
  const std::int64_t n = n_, B = batch_, O = obs_dim_, A = act_dim_;
  const std::int64_t nO = n * O, nA = n * A, D = nO + nA;
  const std::int64_t R = next_critic_in_.size(1);
  float* critic_in = critic_in_.data_ptr<float>();
  float* actor_in = actor_in_.data_ptr<float>();
  float* target_actor_in = target_actor_in_.data_ptr<float>();
  float* next_critic_in = next_critic_in_.data_ptr<float>();
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t t = indices[i * B + b];
      const std::int64_t row = i * B + b;
      std::memcpy(critic_in + row * D, buffer.obs(t), nO * sizeof(float));
      std::memcpy(critic_in + row * D + nO, buffer.actions(t), nA * sizeof(float));
      std::memcpy(actor_in + row * O, buffer.obs(t) + i * O, O * sizeof(float));
      for (std::int64_t j = 0; j < n; ++j)
        std::memcpy(target_actor_in + (j * n * B + row) * O, buffer.next_obs(t) + j * O,
                    O * sizeof(float));
      for (std::int64_t half = 0; half * B < R; ++half)
        std::memcpy(next_critic_in + (i * R + half * B + b) * D, buffer.next_obs(t),
                    nO * sizeof(float));
      reward_[row] = buffer.rewards(t)[i];
      // terminated: no bootstrap; truncated (timeout): bootstrap as from any other state
      not_terminated_[row] = buffer.terminated(t) ? 0.0f : 1.0f;
      std::memcpy(mu_own_.data() + row * A, buffer.mu_action(t) + i * A, A * sizeof(float));
    }
  }
}

void Learner::update_critics(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
                             Rng* noise_rng, UpdateStats& stats) {
  const std::int64_t n = n_, B = batch_, A = act_dim_;
  const std::int64_t nO = n * obs_dim_, nA = n * A, D = nO + nA;
  const bool spa_target = cfg_.critic_target == CriticTarget::kSpa;
  const std::int64_t halves = spa_target ? 2 : 1, R = halves * B;

  // --- critic target: a'_j = pi'_j(o'_j) for every agent j on agent i's samples ---
  const auto& next_actions = target_actor_->forward(target_actor_in_, target_actor_tape_);
  const float* next_a = next_actions.data_ptr<float>();
  const bool smooth = twin_critics() && cfg_.target_noise_sigma > 0;
  if (smooth) {
    if (!noise_rng)
      throw std::invalid_argument("Learner::update: matd3's target smoothing needs a noise generator");
    smooth_target_actions(next_actions, *noise_rng);
    next_a = next_actions_.data();
  }
  // next_actions [n_j, n_i B, A] -> the action columns of next_critic_in_ [n_i, halves, B, n_j, A]
  float* next_critic_in = next_critic_in_.data_ptr<float>();
  for (std::int64_t i = 0; i < n; ++i)
    for (std::int64_t row = 0; row < R; ++row)
      for (std::int64_t j = 0; j < n; ++j)
        std::memcpy(next_critic_in + (i * R + row) * D + nO + j * A,
                    next_a + (j * n * B + i * B + row % B) * A, A * sizeof(float));
  if (spa_target) {
    // SPA-MARL: the second half replaces agent i's own action by mu(o'_i); a'_{j!=i} = pi'_j
    for (std::int64_t i = 0; i < n; ++i)
      for (std::int64_t b = 0; b < B; ++b)
        std::memcpy(next_critic_in + (i * R + B + b) * D + nO + i * A,
                    buffer.mu_next_action(indices[i * B + b]) + i * A, A * sizeof(float));
  }
  const auto& q_next = target_critic_->forward(next_critic_in_, target_critic_tape_);  // [n, R, 1]
  const float* qn = q_next.data_ptr<float>();
  // matd3: the smaller of the two target critics, row by row
  const float* qn2 =
      twin_critics()
          ? target_critic2_->forward(next_critic_in_, target_critic2_tape_).data_ptr<float>()
          : nullptr;
  auto q_target = [&](std::int64_t row) { return qn2 ? std::min(qn[row], qn2[row]) : qn[row]; };

  // y_i = r_i + gamma (1 - terminated) Q'_i;  SPA: Q'_i = max(Q'_i(pi'), Q'_i(mu_i, pi'_-i))
  trace_.target.resize(n * B);
  const auto gamma = static_cast<float>(cfg_.gamma);
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t b = 0; b < B; ++b) {
      float q = q_target(i * R + b);
      if (spa_target) q = std::max(q, q_target(i * R + B + b));
      trace_.target[i * B + b] = reward_[i * B + b] + gamma * not_terminated_[i * B + b] * q;
    }
  }

  // --- critic loss: mean_b (Q_i(o, a) - y_i)^2;  dL/dQ = 2 (Q - y) / B ---
  auto regress = [&](BatchedMlp& critic, MlpTape& tape, FlatAdam& adam, bool keep_trace) {
    const auto& q = critic->forward(critic_in_, tape);  // [n, B, 1]
    const float* qp = q.data_ptr<float>();
    float* grad = grad_q_.data_ptr<float>();
    if (keep_trace) trace_.q.assign(qp, qp + n * B);
    double loss = 0.0;
    for (std::int64_t k = 0; k < n * B; ++k) {
      const float diff = qp[k] - trace_.target[k];
      loss += static_cast<double>(diff) * diff;
      grad[k] = 2.0f * diff / static_cast<float>(B);
    }
    critic->backward(tape, grad_q_, /*param_grads=*/true, /*input_grad=*/false);
    if (cfg_.grad_clip_norm > 0)
      clip_grad_norm_per_agent(critic->grad_flat().data_ptr<float>(), critic->segments(),
                               static_cast<int>(n), cfg_.grad_clip_norm);
    adam.step(critic->flat().data_ptr<float>(), critic->grad_flat().data_ptr<float>());
    return loss / static_cast<double>(n * B);
  };
  stats.critic_loss = regress(critic_, critic_tape_, critic_adam_, true);
  if (twin_critics())
    stats.critic_loss =
        0.5 * (stats.critic_loss + regress(critic2_, critic2_tape_, *critic2_adam_, false));
}

void Learner::update_actors(const ReplayBuffer& buffer, const std::vector<std::int64_t>& indices,
                            UpdateStats& stats) {
  const std::int64_t n = n_, B = batch_, A = act_dim_;
  const std::int64_t nO = n * obs_dim_, nA = n * A, D = nO + nA;
  const bool dac = cfg_.actor_loss == ActorLoss::kDac;
  const bool clone = cfg_.actor_loss != ActorLoss::kMaddpg;
  // the Q_mu half: DAC's mask needs it; log_q_mu evaluates it for train.csv alone, and as the
  // backward below reads only half 0's rows it changes no gradient
  const bool mu_half = evaluates_q_mu();
  const std::int64_t halves = mu_half ? 2 : 1;

  // --- actor: pi_i(o_i) [n, B, A] ---
  const auto& pi = actor_->forward(actor_in_, actor_tape_);

  // critic inputs [n, halves, B, D]: (o, a) from the buffer; half 0 puts pi_i(o_i) in agent i's
  // slot (Q_pi); the DAC half puts mu there (Q_mu), or mu(o_j) in every slot (mu_reference all)
  float* q_in = actor_q_in_.data_ptr<float>();
  const float* buffer_in = critic_in_.data_ptr<float>();
  const float* u_pi = pi.data_ptr<float>();
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t half = 0; half < halves; ++half)
      std::memcpy(q_in + (i * halves + half) * B * D, buffer_in + i * B * D, B * D * sizeof(float));
    for (std::int64_t b = 0; b < B; ++b) {
      // half 0: pi_i(o_i) in agent i's own action slot
      std::memcpy(q_in + (i * halves * B + b) * D + nO + i * A, u_pi + (i * B + b) * A,
                  A * sizeof(float));
      if (!mu_half) continue;
      float* actions = q_in + (i * halves * B + B + b) * D + nO;
      if (cfg_.mu_reference == MuReference::kOwn)
        std::memcpy(actions + i * A, mu_own_.data() + (i * B + b) * A, A * sizeof(float));
      else
        std::memcpy(actions, buffer.mu_action(indices[i * B + b]), nA * sizeof(float));
    }
  }
  const auto& q = critic_->forward(actor_q_in_, critic_actor_tape_);  // [n, halves B, 1]
  const float* qp = q.data_ptr<float>();

  // alpha_i = mean_b |Q_pi|, a number (detached: no gradient flows through it);
  // the DAC mask clones only where the critic rates mu's action above the actor's
  trace_.q_pi.resize(n * B);
  trace_.q_mu.assign(mu_half ? n * B : 0, 0.0f);
  trace_.mask.resize(n * B);
  trace_.alpha.assign(n, 0.0);
  double q_sum = 0.0, q_mu_sum = 0.0, mask_sum = 0.0;
  for (std::int64_t i = 0; i < n; ++i) {
    double abs_sum = 0.0;
    for (std::int64_t b = 0; b < B; ++b) {
      const float q_pi = qp[i * halves * B + b];
      trace_.q_pi[i * B + b] = q_pi;
      abs_sum += std::fabs(q_pi);
      q_sum += q_pi;
      float m = clone ? 1.0f : 0.0f;
      if (mu_half) {
        const float q_mu = qp[i * halves * B + B + b];
        trace_.q_mu[i * B + b] = q_mu;
        q_mu_sum += q_mu;
        if (dac) m = q_mu > q_pi ? 1.0f : 0.0f;
      }
      trace_.mask[i * B + b] = m;
      mask_sum += m;
    }
    if (clone) trace_.alpha[i] = abs_sum / static_cast<double>(B);
  }

  // --- actor loss: -mean_b Q_pi + alpha_i mean_b[ |pi_i - mu|^2 mask ] + c mean(pre^2) ---
  // dL/da_i of the first term, through the critic: backward of dL/dQ_pi = -1/B on half 0
  const auto grad_critic_in =
      critic_->backward(critic_actor_tape_, grad_q_pi_, /*param_grads=*/false,
                        /*input_grad=*/true, /*rows=*/B);  // [n, B, D]
  const float* g_in = grad_critic_in.data_ptr<float>();
  const float* u = pi.data_ptr<float>();
  const float* pre = actor_tape_.out_pre.data_ptr<float>();
  float* g_pre = grad_actor_pre_.data_ptr<float>();
  const double inv_b = 1.0 / static_cast<double>(B);
  const double preact_scale = 2.0 * cfg_.preact_penalty / static_cast<double>(B * A);
  double clone_sum = 0.0, preact_sum = 0.0;
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t row = i * B + b;
      const float m = trace_.mask[row];
      for (std::int64_t c = 0; c < A; ++c) {
        const std::int64_t k = row * A + c;
        double g = g_in[row * D + nO + i * A + c];
        if (clone) {
          // the distance in the box; the angle's difference wraps modulo 2 (d/dpi of it is 1)
          const double diff = box_difference(u[k], mu_own_[k], c == cfg_.angle_component);
          clone_sum += trace_.alpha[i] * m * diff * diff * inv_b;
          g += trace_.alpha[i] * m * 2.0 * diff * inv_b;
        }
        preact_sum += static_cast<double>(pre[k]) * pre[k];
        // through the output tanh, plus the optional pre-tanh penalty
        g_pre[k] = static_cast<float>(g * (1.0 - static_cast<double>(u[k]) * u[k]) +
                                      preact_scale * pre[k]);
      }
    }
  }
  actor_->backward(actor_tape_, grad_actor_pre_, /*param_grads=*/true, /*input_grad=*/false,
                   /*rows=*/-1, /*grad_is_pre=*/true);
  stats.actor_grad_norm =
      cfg_.grad_clip_norm > 0
          ? clip_grad_norm_per_agent(actor_->grad_flat().data_ptr<float>(), actor_->segments(),
                                     static_cast<int>(n), cfg_.grad_clip_norm)
          : mean_grad_norm_per_agent(actor_->grad_flat().data_ptr<float>(), actor_->segments(),
                                     static_cast<int>(n));
  actor_adam_.step(actor_->flat().data_ptr<float>(), actor_->grad_flat().data_ptr<float>());

  const double per_agent = 1.0 / static_cast<double>(n);
  double alpha_mean = 0.0;
  for (double a : trace_.alpha) alpha_mean += a * per_agent;
  stats.q_mean = q_sum / static_cast<double>(n * B);
  stats.q_mu_mean = mu_half ? q_mu_sum / static_cast<double>(n * B)
                            : std::numeric_limits<double>::quiet_NaN();
  stats.alpha = alpha_mean;
  stats.clone_fraction = mask_sum / static_cast<double>(n * B);
  stats.actor_loss = -stats.q_mean + clone_sum * per_agent +
                     cfg_.preact_penalty * preact_sum / static_cast<double>(n * B * A);
}

void Learner::act(const AgentArray& observations, AgentArray& actions) {
  // observations [n, O] -> actions [n, A]
  TORCH_CHECK(observations.rows() == n_ && observations.cols() == obs_dim_,
              "Learner::act: expected observations [", n_, ", ", obs_dim_, "], got [",
              observations.rows(), ", ", observations.cols(), "]");
  c10::InferenceMode inference;
  float* in = act_in_.data_ptr<float>();
  for (std::int64_t k = 0; k < n_ * obs_dim_; ++k) in[k] = static_cast<float>(observations.data()[k]);
  const auto& out = actor_->forward(act_in_, act_tape_);
  const float* o = out.data_ptr<float>();
  actions.resize(n_, act_dim_);
  for (std::int64_t k = 0; k < n_ * act_dim_; ++k) actions.data()[k] = o[k];
}

void Learner::save(CheckpointWriter& out) const {
  auto put = [&](const std::string& name, const BatchedMlp& net) {
    save_floats(out, name, net->flat().data_ptr<float>(), net->flat().numel());
  };
  put("learner.actor", actor_);
  put("learner.critic", critic_);
  put("learner.target_actor", target_actor_);
  put("learner.target_critic", target_critic_);
  auto put_adam = [&](const std::string& name, const FlatAdam& adam) {
    auto& a = const_cast<FlatAdam&>(adam);
    save_floats(out, name + ".m", a.first_moment().data(), a.size());
    save_floats(out, name + ".v", a.second_moment().data(), a.size());
    const std::int64_t steps = a.steps();
    out.put(name + ".steps", &steps, sizeof(steps));
  };
  put_adam("learner.actor_adam", actor_adam_);
  put_adam("learner.critic_adam", critic_adam_);
  if (twin_critics()) {
    put("learner.critic2", critic2_);
    put("learner.target_critic2", target_critic2_);
    put_adam("learner.critic2_adam", *critic2_adam_);
    out.put("learner.updates", &updates_, sizeof(updates_));
    const UpdateStats& l = last_actor_stats_;
    const double last[] = {l.actor_loss, l.alpha, l.clone_fraction, l.q_mean, l.q_mu_mean,
                           l.actor_grad_norm};
    out.put("learner.last_actor_stats", last, sizeof(last));
  }
}

void Learner::load(const CheckpointReader& in) {
  auto get = [&](const std::string& name, BatchedMlp& net) {
    load_floats(in, name, net->flat().data_ptr<float>(), net->flat().numel());
  };
  get("learner.actor", actor_);
  get("learner.critic", critic_);
  get("learner.target_actor", target_actor_);
  get("learner.target_critic", target_critic_);
  auto get_adam = [&](const std::string& name, FlatAdam& adam) {
    load_floats(in, name + ".m", adam.first_moment().data(), adam.size());
    load_floats(in, name + ".v", adam.second_moment().data(), adam.size());
    std::int64_t steps = 0;
    in.get(name + ".steps", &steps, sizeof(steps));
    adam.set_steps(steps);
  };
  get_adam("learner.actor_adam", actor_adam_);
  get_adam("learner.critic_adam", critic_adam_);
  if (twin_critics()) {
    get("learner.critic2", critic2_);
    get("learner.target_critic2", target_critic2_);
    get_adam("learner.critic2_adam", *critic2_adam_);
    in.get("learner.updates", &updates_, sizeof(updates_));
    double last[6];
    in.get("learner.last_actor_stats", last, sizeof(last));
    UpdateStats& l = last_actor_stats_;
    l.actor_loss = last[0];
    l.alpha = last[1];
    l.clone_fraction = last[2];
    l.q_mean = last[3];
    l.q_mu_mean = last[4];
    l.actor_grad_norm = last[5];
  }
}

}  // namespace spa
