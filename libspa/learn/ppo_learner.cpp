// MAPPO and IPPO (ppo_learner.hpp), one update top to bottom:
//   prepare:  GAE(gamma, lambda) over the rollout, truncations bootstrapped from V(final obs);
//             the value normaliser's update with the returns; the advantages normalised
//   epochs:   E passes, each over M shuffled minibatches of R = T B / M env steps (all agents):
//     policy: ratio = exp(log pi(x) - log pi_old(x)) on the rollout's own pre-tanh samples x (the
//             tanh's Jacobian cancels in the ratio), L = -mean min(ratio A, clip(ratio) A)
//             - c_ent mean H, H the squashed Gaussian's entropy estimated on the rollout's draws
//             eps by reparameterisation: H = sum_k log sigma_k + eps_k^2 / 2 + log(2 pi) / 2
//             + log(1 - tanh^2(mu_k + sigma_k eps_k)); the global gradient norm clipped (with the
//             log-std's), Adam, then the log-std clamped to its bounds
//     value:  L = value_coef mean max(h(R - V), h(R - V_clip)), V_clip = V_old + clamp(V - V_old,
//             +-value_clip), R the normalised return, h Huber (or e^2 / 2); clip, Adam.
// Each loss is followed by its gradient with respect to the network's output (the policy's
// before its tanh); the network's backward (libspa/nn, or autograd under the torch backend) does
// the rest. The detail each step takes from CleanRL's and MAPPO's PPO is named where it happens.

#include "spa/learn/ppo_learner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace spa {

namespace {

constexpr double kLogTwoPi = 1.8378770664093453;  // log(2 pi)

// log(1 - tanh^2 x) = 2 (log 2 - x - softplus(-2 x)), without the cancellation of 1 - tanh^2
double log_one_minus_tanh2(double x) {
  const double y = -2.0 * x;
  const double softplus = y > 0 ? y + std::log1p(std::exp(-y)) : std::log1p(std::exp(y));
  return 2.0 * (std::log(2.0) - x - softplus);
}

// Huber's loss of an error e (MAPPO's huber_loss; delta 0: e^2 / 2) and its derivative
double huber(double e, double delta) {
  if (delta <= 0 || std::fabs(e) <= delta) return 0.5 * e * e;
  return delta * (std::fabs(e) - 0.5 * delta);
}
double huber_grad(double e, double delta) {
  if (delta <= 0 || std::fabs(e) <= delta) return e;
  return e > 0 ? delta : -delta;
}

std::int64_t groups_of(const PpoConfig& p, const LearnerConfig& l, std::int64_t n) {
  return p.share_parameters || shared_networks(l) ? 1 : n;
}

nn::MlpShape shape(std::int64_t groups, std::int64_t in, const std::vector<int>& hidden, std::int64_t out,
                   bool tanh_output) {
  return {groups, in, {hidden.begin(), hidden.end()}, out, tanh_output, {}};
}

const PpoConfig& checked(const PpoConfig& p, const LearnerConfig& l, const Slice& set) {
  p.validate();
  if (p.agent_id && shared_networks(l))
    throw std::invalid_argument(std::string("invalid ppo.agent_id = true with learner.network = ") +
                                network_kind_name(l.network) +
                                ": the set network's size does not depend on the number of agents, and an "
                                "agent id would tie it to one (set ppo.agent_id = false)");
  if (shared_networks(l) && set.members < 1)
    throw std::invalid_argument(std::string("learner.network = ") + network_kind_name(l.network) +
                                " needs observations with a set of neighbour records (an observation slice "
                                "with members > 0): set env.neighbours = k");
  return p;
}

}  // namespace

float gaussian_log_prob(const float* x, const float* mu, const float* log_std, std::int64_t dim) {
  double lp = 0.0;
  for (std::int64_t k = 0; k < dim; ++k) {
    const double z = (static_cast<double>(x[k]) - mu[k]) / std::exp(static_cast<double>(log_std[k]));
    lp += -0.5 * z * z - log_std[k];
  }
  return static_cast<float>(lp - 0.5 * kLogTwoPi * static_cast<double>(dim));
}

struct PpoLearner::MinibatchSums {
  double policy_loss = 0, value_loss = 0, entropy = 0, kl = 0, clipped = 0;
  double actor_norm = 0, critic_norm = 0;
  std::int64_t steps = 0;
};

PpoLearner::PpoLearner(const PpoConfig& ppo, const LearnerConfig& learner, ValueInput value_input, int num_agents,
                       int obs_dim, int act_dim, Rng& init_rng, const Slice& neighbour_set)
    : cfg_(checked(ppo, learner, neighbour_set)),
      lc_(learner),
      value_input_(value_input),
      n_(num_agents),
      obs_dim_(obs_dim),
      act_dim_(act_dim),
      set_(shared_networks(learner) ? neighbour_set : Slice{}),
      backend_(network_backend(learner.backend)),
      log_std_(groups_of(ppo, learner, num_agents)) {
  const std::int64_t n = n_, O = obs_dim_, A = act_dim_, G = groups_of(cfg_, lc_, n);
  const std::int64_t id = cfg_.agent_id ? n : 0;
  policy_dim_ = O + id;
  nn::MlpShape value_shape;
  if (value_input_ == ValueInput::kOwn) {
    value_dim_ = O + id;
    value_shape = shape(G, value_dim_, cfg_.critic_hidden, 1, false);
  } else if (set_.members > 0) {
    // MAPPO over a neighbourhood: o_i, then per record s of o_i the record and the observation
    // of the agent in it, pooled by the set encoder (or attention): size-free in n
    const std::int64_t k = set_.members, S = set_.member_size();
    value_dim_ = O + k * (S + O);
    value_shape = shape(G, value_dim_, cfg_.critic_hidden, 1, false);
    value_shape.set = {k, S + O, S - 1, {lc_.set_encoder.begin(), lc_.set_encoder.end()},
                       lc_.network == NetworkKind::kAttention ? lc_.attention_heads : 0};
  } else {
    value_dim_ = n * O + id;
    value_shape = shape(G, value_dim_, cfg_.critic_hidden, 1, false);
  }
  // the policy's mean network is a tanh actor read before its tanh; the policy first, then V
  actor_ = backend_.network(shape(G, policy_dim_, cfg_.actor_hidden, A, true));
  actor_->reset_parameters(init_rng);
  critic_ = backend_.network(value_shape);
  critic_->reset_parameters(init_rng);
  log_std_.add("log_std", 1, A);
  std::fill(log_std_.values(), log_std_.values() + log_std_.size(), static_cast<float>(cfg_.log_std_init));
  // Adam with MAPPO's and CleanRL's epsilon, torch's betas
  actor_adam_ = backend_.adam(*actor_, {cfg_.actor_lr, 0.9, 0.999, cfg_.adam_eps});
  critic_adam_ = backend_.adam(*critic_, {cfg_.critic_lr, 0.9, 0.999, cfg_.adam_eps});
  log_std_adam_ = std::make_unique<FlatAdam>(log_std_.size(), AdamOptions{cfg_.actor_lr, 0.9, 0.999, cfg_.adam_eps});
  value_norms_.assign(static_cast<std::size_t>(critic_->params().groups()), ValueNorm{});
  act_tape_ = actor_->make_tape();
  actor_tape_ = actor_->make_tape();
  value_tape_ = critic_->make_tape();
  critic_tape_ = critic_->make_tape();
}

// --- inputs ----------------------------------------------------------------------------------

void PpoLearner::put_policy_row(const float* step_obs, std::int64_t i, float* row) const {
  std::copy_n(step_obs + i * obs_dim_, obs_dim_, row);
  if (cfg_.agent_id)
    for (std::int64_t j = 0; j < n_; ++j) row[obs_dim_ + j] = j == i ? 1.0f : 0.0f;
}

void PpoLearner::put_value_row(const float* step_obs, const std::int32_t* step_ids, std::int64_t i, float* row) const {
  const std::int64_t n = n_, O = obs_dim_;
  const float* own = step_obs + i * O;
  std::copy_n(own, O, row);
  std::int64_t col = O;
  if (value_input_ == ValueInput::kJoint && set_.members > 0) {
    const std::int64_t k = set_.members, S = set_.member_size();
    for (std::int64_t s = 0; s < k; ++s, col += S + O) {
      const std::int32_t j = step_ids[i * k + s];
      if (j < 0) {
        std::fill(row + col, row + col + S + O, 0.0f);  // padding: absent (presence 0)
        continue;
      }
      std::copy_n(own + set_.offset + s * S, S, row + col);
      std::copy_n(step_obs + j * O, O, row + col + S);
    }
    return;
  }
  if (value_input_ == ValueInput::kJoint)  // the others in index order, as an observation lists them
    for (std::int64_t j = 0; j < n; ++j)
      if (j != i) std::copy_n(step_obs + j * O, O, row + col), col += O;
  if (cfg_.agent_id)
    for (std::int64_t j = 0; j < n; ++j) row[col + j] = j == i ? 1.0f : 0.0f;
}

// --- acting ----------------------------------------------------------------------------------

void PpoLearner::act(PpoRollout& r, std::int64_t t, Rng& rng, double* actions) {
  const std::int64_t n = n_, B = r.envs, O = obs_dim_, A = act_dim_, k = r.records;
  act_in_.resize(n, B, policy_dim_);
  value_in_.resize(n, B, value_dim_);
  for (std::int64_t b = 0; b < B; ++b) {
    const float* step_obs = r.obs.data() + r.at(t, b, 0) * O;
    const std::int32_t* step_ids = k > 0 ? r.ids.data() + r.at(t, b, 0) * k : nullptr;
    for (std::int64_t i = 0; i < n; ++i) {
      put_policy_row(step_obs, i, act_in_.row(i, b));
      put_value_row(step_obs, step_ids, i, value_in_.row(i, b));
    }
  }
  actor_->evaluate(act_in_, *act_tape_);
  const nn::Tensor3& mu = actor_->pre_output(*act_tape_);  // [n, B, A]
  const std::int64_t G = actor_->params().groups();
  for (std::int64_t b = 0; b < B; ++b)
    for (std::int64_t i = 0; i < n; ++i) {
      const std::int64_t e = r.at(t, b, i);
      const float* ls = log_std_.value(0, G == 1 ? 0 : i);
      float* x = r.pre.data() + e * A;
      float* eps = r.eps.data() + e * A;
      const float* m = mu.row(i, b);
      for (std::int64_t c = 0; c < A; ++c) {
        eps[c] = static_cast<float>(rng.normal());
        x[c] = m[c] + std::exp(ls[c]) * eps[c];
        actions[(b * n + i) * A + c] = std::tanh(static_cast<double>(x[c]));
      }
      r.logp[static_cast<std::size_t>(e)] = gaussian_log_prob(x, m, ls, A);
    }
  const nn::Tensor3& v = critic_->evaluate(value_in_, *value_tape_);  // [n, B, 1]
  const std::int64_t Gv = critic_->params().groups();
  for (std::int64_t b = 0; b < B; ++b)
    for (std::int64_t i = 0; i < n; ++i) {
      const std::int64_t e = r.at(t, b, i);
      const float raw = v.at(i, b, 0);
      r.value_raw[static_cast<std::size_t>(e)] = raw;
      r.value[static_cast<std::size_t>(e)] =
          cfg_.value_norm ? value_norms_[static_cast<std::size_t>(Gv == 1 ? 0 : i)].denormalise(raw) : raw;
    }
}

void PpoLearner::values(const float* obs, const std::int32_t* ids, std::int64_t count, float* out) {
  const std::int64_t n = n_, O = obs_dim_, k = set_.members;
  value_in_.resize(n, count, value_dim_);
  for (std::int64_t b = 0; b < count; ++b)
    for (std::int64_t i = 0; i < n; ++i)
      put_value_row(obs + b * n * O, ids && k > 0 ? ids + b * n * k : nullptr, i, value_in_.row(i, b));
  const nn::Tensor3& v = critic_->evaluate(value_in_, *value_tape_);
  const std::int64_t Gv = critic_->params().groups();
  for (std::int64_t b = 0; b < count; ++b)
    for (std::int64_t i = 0; i < n; ++i) {
      const float raw = v.at(i, b, 0);
      out[b * n + i] = cfg_.value_norm ? value_norms_[static_cast<std::size_t>(Gv == 1 ? 0 : i)].denormalise(raw) : raw;
    }
}

void PpoLearner::bootstrap_values(PpoRollout& r, std::int64_t t) {
  values(r.obs.data() + r.at(t, 0, 0) * obs_dim_, r.records > 0 ? r.ids.data() + r.at(t, 0, 0) * r.records : nullptr,
         r.envs, r.value.data() + r.at(t, 0, 0));
}

// --- the update ------------------------------------------------------------------------------

void PpoLearner::prepare(PpoRollout& r) {
  compute_gae(r, cfg_.gamma, cfg_.gae_lambda);
  // MAPPO's ValueNorm learns from the returns before V is fitted to them
  if (cfg_.value_norm) {
    const std::int64_t Gv = critic_->params().groups(), count = static_cast<std::int64_t>(r.ret.size());
    if (Gv == 1) value_norms_[0].update(r.ret.data(), count);
    else
      for (std::int64_t i = 0; i < n_; ++i) value_norms_[static_cast<std::size_t>(i)].update(r.ret.data() + i, count / n_, n_);
  }
  if (cfg_.advantage_norm) normalise_advantages(r);
}

void PpoLearner::gather(const PpoRollout& r, const std::vector<std::int64_t>& steps) {
  const std::int64_t n = n_, R = static_cast<std::int64_t>(steps.size()), O = obs_dim_, k = r.records;
  act_in_.resize(n, R, policy_dim_);
  value_in_.resize(n, R, value_dim_);
  for (std::int64_t row = 0; row < R; ++row) {
    const std::int64_t s = steps[static_cast<std::size_t>(row)];
    const float* step_obs = r.obs.data() + s * n * O;
    const std::int32_t* step_ids = k > 0 ? r.ids.data() + s * n * k : nullptr;
    for (std::int64_t i = 0; i < n; ++i) {
      put_policy_row(step_obs, i, act_in_.row(i, row));
      put_value_row(step_obs, step_ids, i, value_in_.row(i, row));
    }
  }
}

double PpoLearner::clip_groups(nn::Network& net, nn::Parameters* extra) {
  nn::Parameters& p = net.params();
  const auto segments = p.segments();
  const std::int64_t G = p.groups();
  double mean_norm = 0.0;
  for (std::int64_t g = 0; g < G; ++g) {
    double sq = 0.0;
    for (const auto& s : segments)
      for (std::int64_t e = 0; e < s.per_agent; ++e) {
        const double v = p.grads()[s.offset + g * s.per_agent + e];
        sq += v * v;
      }
    if (extra)
      for (std::int64_t c = 0; c < act_dim_; ++c) {
        const double v = extra->grad(0, g)[c];
        sq += v * v;
      }
    const double norm = std::sqrt(sq);
    mean_norm += norm / static_cast<double>(G);
    if (cfg_.max_grad_norm <= 0) continue;
    // torch's clip_grad_norm_: scaled by max / (norm + 1e-6) when that is below 1
    const double scale = cfg_.max_grad_norm / (norm + 1e-6);
    if (scale >= 1.0) continue;
    for (const auto& s : segments) {
      float* grad = p.grads() + s.offset + g * s.per_agent;
      for (std::int64_t e = 0; e < s.per_agent; ++e) grad[e] = static_cast<float>(grad[e] * scale);
    }
    if (extra)
      for (std::int64_t c = 0; c < act_dim_; ++c) extra->grad(0, g)[c] = static_cast<float>(extra->grad(0, g)[c] * scale);
  }
  return mean_norm;
}

void PpoLearner::policy_step(const PpoRollout& r, const std::vector<std::int64_t>& steps, MinibatchSums& sums) {
  const std::int64_t n = n_, R = static_cast<std::int64_t>(steps.size()), A = act_dim_;
  const std::int64_t G = actor_->params().groups();
  // each group's loss is the mean over the samples it sees
  const double per_sample = 1.0 / static_cast<double>(G == 1 ? n * R : R);
  const double lo = 1.0 - cfg_.clip, hi = 1.0 + cfg_.clip, c_ent = cfg_.entropy_coef;
  actor_->forward(act_in_, *actor_tape_);
  const nn::Tensor3& mu = actor_->pre_output(*actor_tape_);  // [n, R, A]
  grad_mu_.resize(n, R, A);
  std::fill(log_std_.grads(), log_std_.grads() + log_std_.size(), 0.0f);
  std::vector<double> grad_ls(static_cast<std::size_t>(G * A), 0.0);
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t g = G == 1 ? 0 : i;
    const float* ls = log_std_.value(0, g);
    for (std::int64_t row = 0; row < R; ++row) {
      const std::int64_t e = steps[static_cast<std::size_t>(row)] * n + i;
      const float* x = r.pre.data() + e * A;
      const float* eps = r.eps.data() + e * A;
      const float* m = mu.row(i, row);
      // the clipped surrogate: min(ratio A, clip(ratio, 1 - c, 1 + c) A)
      const double log_ratio = static_cast<double>(gaussian_log_prob(x, m, ls, A)) - r.logp[static_cast<std::size_t>(e)];
      const double ratio = std::exp(log_ratio);
      const double adv = r.advantage[static_cast<std::size_t>(e)];
      const double unclipped = ratio * adv, clipped = std::clamp(ratio, lo, hi) * adv;
      sums.policy_loss -= std::min(unclipped, clipped) * per_sample;
      // d(-min)/d log pi: through the unclipped term where it is the smaller (or equal: then the
      // ratio is inside the clip, whose derivative is 1); the clipped term's is 0 outside it
      const double g_logp = unclipped <= clipped ? -adv * ratio : 0.0;
      sums.kl += ((ratio - 1.0) - log_ratio) * per_sample;
      sums.clipped += (std::fabs(ratio - 1.0) > cfg_.clip ? 1.0 : 0.0) * per_sample;
      for (std::int64_t c = 0; c < A; ++c) {
        const double sigma = std::exp(static_cast<double>(ls[c]));
        const double z = (static_cast<double>(x[c]) - m[c]) / sigma;
        // the entropy bonus on the rollout's draw: x~ = mu + sigma eps, tanh's log-Jacobian
        const double xt = m[c] + sigma * eps[c], th = std::tanh(xt);
        const double h = ls[c] + 0.5 * static_cast<double>(eps[c]) * eps[c] + 0.5 * kLogTwoPi + log_one_minus_tanh2(xt);
        sums.entropy += h * per_sample;
        // dlog pi/dmu = z / sigma, dlog pi/dlog sigma = z^2 - 1; dH/dmu = -2 tanh(x~),
        // dH/dlog sigma = 1 - 2 tanh(x~) sigma eps
        grad_mu_.at(i, row, c) = static_cast<float>((g_logp * z / sigma + c_ent * 2.0 * th) * per_sample);
        grad_ls[static_cast<std::size_t>(g * A + c)] +=
            (g_logp * (z * z - 1.0) - c_ent * (1.0 - 2.0 * th * sigma * eps[c])) * per_sample;
      }
    }
  }
  actor_->backward(*actor_tape_, grad_mu_, /*param_grads=*/true, /*input_grad=*/false, /*grad_is_pre=*/true);
  for (std::int64_t k = 0; k < G * A; ++k) log_std_.grads()[k] = static_cast<float>(grad_ls[static_cast<std::size_t>(k)]);
  // MAPPO clips the policy's global norm, its log-std included (it is a parameter of the actor)
  sums.actor_norm += clip_groups(*actor_, &log_std_);
  actor_adam_->step(actor_->params().values(), actor_->params().grads());
  log_std_adam_->step(log_std_.values(), log_std_.grads());
  for (std::int64_t k = 0; k < log_std_.size(); ++k)
    log_std_.values()[k] = std::clamp(log_std_.values()[k], static_cast<float>(cfg_.log_std_min),
                                      static_cast<float>(cfg_.log_std_max));
}

void PpoLearner::value_step(const PpoRollout& r, const std::vector<std::int64_t>& steps, MinibatchSums& sums) {
  const std::int64_t n = n_, R = static_cast<std::int64_t>(steps.size());
  const std::int64_t G = critic_->params().groups();
  const double per_sample = 1.0 / static_cast<double>(G == 1 ? n * R : R);
  const double c = cfg_.value_clip, delta = cfg_.huber_delta;
  const nn::Tensor3& v = critic_->forward(value_in_, *critic_tape_);  // [n, R, 1]
  grad_v_.resize(n, R, 1);
  for (std::int64_t i = 0; i < n; ++i) {
    const ValueNorm& norm = value_norms_[static_cast<std::size_t>(G == 1 ? 0 : i)];
    for (std::int64_t row = 0; row < R; ++row) {
      const std::int64_t e = steps[static_cast<std::size_t>(row)] * n + i;
      const float ret = r.ret[static_cast<std::size_t>(e)];
      const double target = cfg_.value_norm ? norm.normalise(ret) : ret;
      const double pred = v.at(i, row, 0), old = r.value_raw[static_cast<std::size_t>(e)];
      const double e1 = target - pred;
      double loss = huber(e1, delta), grad = -huber_grad(e1, delta);
      if (c > 0) {
        // MAPPO's clipped value loss: the larger of the two; through V_clip only inside the clamp
        const double moved = pred - old, clipped = old + std::clamp(moved, -c, c), e2 = target - clipped;
        const double loss2 = huber(e2, delta);
        if (loss2 > loss) {
          loss = loss2;
          grad = std::fabs(moved) <= c ? -huber_grad(e2, delta) : 0.0;
        }
      }
      sums.value_loss += loss * per_sample;
      grad_v_.at(i, row, 0) = static_cast<float>(cfg_.value_coef * grad * per_sample);
    }
  }
  critic_->backward(*critic_tape_, grad_v_, /*param_grads=*/true, /*input_grad=*/false);
  sums.critic_norm += clip_groups(*critic_, nullptr);
  critic_adam_->step(critic_->params().values(), critic_->params().grads());
}

PpoStats PpoLearner::epochs(PpoRollout& r, const std::vector<std::vector<std::vector<std::int64_t>>>& minibatches,
                            double lr_scale) {
  PpoStats stats;
  // explained variance of the rollout's values (return units) before the epochs
  {
    const std::int64_t count = static_cast<std::int64_t>(r.ret.size());
    double sy = 0, sy2 = 0, sd = 0, sd2 = 0;
    for (std::int64_t e = 0; e < count; ++e) {
      const double y = r.ret[static_cast<std::size_t>(e)], d = y - r.value[static_cast<std::size_t>(e)];
      sy += y, sy2 += y * y, sd += d, sd2 += d * d;
    }
    const double vy = sy2 / count - (sy / count) * (sy / count), vd = sd2 / count - (sd / count) * (sd / count);
    stats.explained_variance = vy > 0 ? 1.0 - vd / vy : std::numeric_limits<double>::quiet_NaN();
  }
  stats.lr = cfg_.actor_lr * lr_scale;
  actor_adam_->set_lr(cfg_.actor_lr * lr_scale);
  log_std_adam_->set_lr(cfg_.actor_lr * lr_scale);
  critic_adam_->set_lr(cfg_.critic_lr * lr_scale);
  MinibatchSums sums;
  for (const auto& epoch : minibatches)
    for (const auto& steps : epoch) {
      gather(r, steps);
      policy_step(r, steps, sums);
      value_step(r, steps, sums);
      ++sums.steps;
    }
  const double per_step = sums.steps > 0 ? 1.0 / static_cast<double>(sums.steps) : 0.0;
  const std::int64_t agents_per_group = actor_->params().groups() == 1 ? 1 : n_;
  // the per-sample means above are over a group's samples; a per-agent network's sum over its
  // groups is n times the mean over agents
  const double per_agent = 1.0 / static_cast<double>(agents_per_group);
  stats.policy_loss = sums.policy_loss * per_step * per_agent;
  stats.entropy = sums.entropy * per_step * per_agent;
  stats.approx_kl = sums.kl * per_step * per_agent;
  stats.clip_fraction = sums.clipped * per_step * per_agent;
  stats.value_loss = sums.value_loss * per_step / static_cast<double>(critic_->params().groups() == 1 ? 1 : n_);
  stats.actor_grad_norm = sums.actor_norm * per_step;
  stats.critic_grad_norm = sums.critic_norm * per_step;
  double ls_sum = 0, ls_max = -std::numeric_limits<double>::infinity();
  for (std::int64_t k = 0; k < log_std_.size(); ++k) {
    ls_sum += log_std_.values()[k];
    ls_max = std::max(ls_max, static_cast<double>(log_std_.values()[k]));
  }
  stats.log_std_mean = ls_sum / static_cast<double>(log_std_.size());
  stats.log_std_max = ls_max;
  return stats;
}

PpoStats PpoLearner::update(PpoRollout& r, Rng& sample_rng, double lr_scale) {
  prepare(r);
  const std::int64_t total = r.samples(), R = total / cfg_.minibatches;
  std::vector<std::vector<std::vector<std::int64_t>>> minibatches(static_cast<std::size_t>(cfg_.epochs));
  order_.resize(static_cast<std::size_t>(total));
  for (auto& epoch : minibatches) {
    // a fresh permutation of the rollout's env steps every epoch (Fisher-Yates)
    for (std::int64_t s = 0; s < total; ++s) order_[static_cast<std::size_t>(s)] = s;
    for (std::int64_t s = total - 1; s > 0; --s)
      std::swap(order_[static_cast<std::size_t>(s)],
                order_[static_cast<std::size_t>(sample_rng.below(static_cast<std::uint64_t>(s + 1)))]);
    for (std::int64_t m = 0; m < cfg_.minibatches; ++m)
      epoch.emplace_back(order_.begin() + m * R, order_.begin() + (m + 1) * R);
  }
  return epochs(r, minibatches, lr_scale);
}

PpoStats PpoLearner::update(PpoRollout& r, const std::vector<std::vector<std::vector<std::int64_t>>>& minibatches,
                            double lr_scale) {
  prepare(r);
  return epochs(r, minibatches, lr_scale);
}

// --- the deterministic policy and checkpoints ------------------------------------------------

ActorWeights PpoLearner::actor_weights() const {
  const nn::Parameters& p = actor_->params();
  ActorWeights w;
  w.obs_dim = static_cast<int>(obs_dim_);
  w.act_dim = static_cast<int>(act_dim_);
  w.hidden = cfg_.actor_hidden;
  if (!cfg_.agent_id) {
    // one network for every agent (shared), or one per agent: as the DDPG family's actors
    w.shared = p.groups() == 1;
    w.num_agents = w.shared ? 1 : static_cast<int>(n_);
    w.params.assign(p.values(), p.values() + p.size());
    return w;
  }
  // one network with an agent id as n per-agent networks: agent i's first layer reads o_i
  // alone, its bias b + W[O + i] (the one-hot's row), the other layers copied
  w.shared = false;
  w.num_agents = static_cast<int>(n_);
  for (const auto& t : p.tensors()) {
    const float* src = p.values() + t.offset;
    const bool first_weight = t.name == "layer0.weight", first_bias = t.name == "layer0.bias";
    const nn::ParamTensor* weight0 = nullptr;
    for (const auto& u : p.tensors())
      if (u.name == "layer0.weight") weight0 = &u;
    for (std::int64_t i = 0; i < n_; ++i) {
      if (first_weight) {
        w.params.insert(w.params.end(), src, src + obs_dim_ * t.cols);
      } else if (first_bias) {
        const float* id_row = p.values() + weight0->offset + (obs_dim_ + i) * weight0->cols;
        for (std::int64_t c = 0; c < t.cols; ++c) w.params.push_back(src[c] + id_row[c]);
      } else {
        w.params.insert(w.params.end(), src, src + t.per_group());
      }
    }
  }
  return w;
}

std::vector<std::tuple<std::string, nn::Parameters*, Optimizer*>> PpoLearner::named_parameters() {
  return {{"ppo.actor", &actor_->params(), actor_adam_.get()},
          {"ppo.log_std", &log_std_, log_std_adam_.get()},
          {"ppo.critic", &critic_->params(), critic_adam_.get()}};
}

void PpoLearner::save(CheckpointWriter& out) const {
  for (auto& [name, params, adam] : const_cast<PpoLearner*>(this)->named_parameters()) save_network(out, name, *params, *adam);
  std::vector<double> norms;
  for (const auto& v : value_norms_) {
    const auto s = v.state();
    norms.insert(norms.end(), s.begin(), s.end());
  }
  out.put("ppo.value_norm", norms.data(), norms.size() * sizeof(double));
}

void PpoLearner::load(const CheckpointReader& in) {
  for (auto& [name, params, adam] : named_parameters()) load_network(in, name, *params, *adam);
  std::vector<double> norms(value_norms_.size() * 3);
  in.get("ppo.value_norm", norms.data(), norms.size() * sizeof(double));
  for (std::size_t g = 0; g < value_norms_.size(); ++g)
    value_norms_[g].set_state({norms[g * 3], norms[g * 3 + 1], norms[g * 3 + 2]});
}

void PpoLearner::load_weights(const CheckpointReader& in) {
  // every tensor read into a copy first: a mismatch leaves the learner as it was
  std::vector<std::vector<float>> values;
  for (auto& [name, params, adam] : named_parameters()) {
    values.emplace_back(params->values(), params->values() + params->size());
    load_tensors(in, name, *params, values.back().data());
  }
  std::vector<double> norms(value_norms_.size() * 3);
  if (in.size_of("ppo.value_norm") != norms.size() * sizeof(double))
    throw std::invalid_argument("the value normalisers of " + in.path().string() + " are " +
                                std::to_string(in.size_of("ppo.value_norm") / (3 * sizeof(double))) +
                                ", this run has " + std::to_string(value_norms_.size()));
  in.get("ppo.value_norm", norms.data(), norms.size() * sizeof(double));
  std::size_t k = 0;
  for (auto& [name, params, adam] : named_parameters()) std::copy(values[k].begin(), values[k].end(), params->values()), ++k;
  for (std::size_t g = 0; g < value_norms_.size(); ++g)
    value_norms_[g].set_state({norms[g * 3], norms[g * 3 + 1], norms[g * 3 + 2]});
}

}  // namespace spa
