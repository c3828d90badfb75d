// PPO's update as CleanRL and MAPPO write it (reference_ppo_update.hpp), in LibTorch autograd:
//   GAE over the rollout, backwards in t (a terminal step bootstraps nothing, a truncated one
//   from V of its last observation), returns = advantages + values;
//   ValueNorm (on-policy's utils/valuenorm.py) updated with the returns, the advantages
//   normalised (mean 0, std 1);
//   per epoch and minibatch, per network group:
//     policy: dist = Normal(mu, exp(log_std)); ratio = exp(dist.log_prob(x) - logp_old);
//             L = -min(ratio A, clamp(ratio, 1 - c, 1 + c) A).mean()
//                 - c_ent (log_prob-free entropy of tanh(dist): -log pi(tanh(mu + sigma eps))).mean()
//             backward, clip_grad_norm_, Adam, log_std clamped
//     value:  L = c_v max(huber(R - V), huber(R - (V_old + clamp(V - V_old, -c, c)))).mean()
//             backward, clip_grad_norm_, Adam.

#include "reference_ppo_update.hpp"

#include <cmath>
#include <stdexcept>

#include "spa/learn/ppo_learner.hpp"
#include "nn_torch.hpp"

namespace spa {

namespace {

torch::Tensor from(const std::vector<float>& v, std::vector<std::int64_t> shape) {
  return torch::from_blob(const_cast<float*>(v.data()), shape).clone();
}

// Huber with delta (0: e^2 / 2), elementwise
torch::Tensor huber(const torch::Tensor& e, double delta) {
  if (delta <= 0) return 0.5 * e.pow(2);
  return torch::nn::functional::huber_loss(e, torch::zeros_like(e),
                                           torch::nn::functional::HuberLossFuncOptions().reduction(torch::kNone).delta(delta));
}

}  // namespace

ReferencePpo::ReferencePpo(PpoLearner& fast, const PpoConfig& cfg, ValueInput value_input, int agents, const Slice& set)
    : cfg_(cfg), value_input_(value_input), n_(agents), set_(set) {
  nn::Network& actor = fast.actor();
  nn::Network& critic = fast.critic();
  act_dim_ = static_cast<int>(actor.shape().out);
  obs_dim_ = static_cast<int>(actor.shape().in) - (cfg.agent_id ? agents : 0);
  const auto G = actor.params().groups();
  for (std::int64_t g = 0; g < G; ++g) {
    ReferencePpoGroup grp;
    grp.policy_pre = test::unbatched_agent(actor, g, /*output_tanh=*/false);
    grp.log_std = torch::from_blob(fast.log_std().value(0, g), {act_dim_}).clone().requires_grad_(true);
    auto policy_params = grp.policy_pre->parameters();
    policy_params.push_back(grp.log_std);
    grp.policy_adam = std::make_unique<torch::optim::Adam>(
        policy_params, torch::optim::AdamOptions(cfg.actor_lr).betas({0.9, 0.999}).eps(cfg.adam_eps));
    std::vector<torch::Tensor> value_params;
    if (critic.has_set()) {
      grp.encoder = test::unbatched_stack(critic, g, "encoder.", static_cast<int>(critic.shape().set.encoder.size()), true);
      grp.head = test::unbatched_stack(critic, g, "", static_cast<int>(critic.num_layers()), false);
      value_params = grp.encoder->parameters();
      for (auto& p : grp.head->parameters()) value_params.push_back(p);
    } else {
      grp.value = test::unbatched_agent(critic, g);
      value_params = grp.value->parameters();
    }
    grp.value_adam = std::make_unique<torch::optim::Adam>(
        value_params, torch::optim::AdamOptions(cfg.critic_lr).betas({0.9, 0.999}).eps(cfg.adam_eps));
    groups_.push_back(std::move(grp));
  }
  norm_mean_.assign(static_cast<std::size_t>(G), 0.0);
  norm_mean_sq_.assign(static_cast<std::size_t>(G), 0.0);
  norm_debias_.assign(static_cast<std::size_t>(G), 0.0);
}

std::pair<double, double> ReferencePpo::value_norm(int g) const {
  const double debias = std::max(norm_debias_[g], 1e-5);
  const double mean = norm_mean_[g] / debias;
  return {mean, std::max(norm_mean_sq_[g] / debias - mean * mean, 1e-2)};
}

torch::Tensor ReferencePpo::policy_input(const torch::Tensor& obs) const {
  if (!cfg_.agent_id) return obs;
  const auto R = obs.size(0);
  const auto id = torch::eye(n_).unsqueeze(0).expand({R, n_, n_});
  return torch::cat({obs, id}, 2);
}

torch::Tensor ReferencePpo::value_of(ReferencePpoGroup& g, const torch::Tensor& obs, const torch::Tensor& ids,
                                     const torch::Tensor& agents) const {
  // obs [R, n, O]; V of agent `agents[j]`'s rows, for each j: [R, len(agents)]
  std::vector<torch::Tensor> out;
  const auto R = obs.size(0);
  for (std::int64_t j = 0; j < agents.size(0); ++j) {
    const auto i = agents[j].item<std::int64_t>();
    const auto own = obs.select(1, i);  // [R, O]
    if (value_input_ == ValueInput::kJoint && set_.members > 0) {
      // o_i's records with the observation of the agent in each, padding zeroed; mean-pooled
      const int k = set_.members, S = set_.member_size();
      const auto present = (ids.select(1, i) >= 0).to(torch::kFloat32);                // [R, k]
      const auto records = own.slice(1, set_.offset, set_.offset + k * S).reshape({R, k, S});
      const auto index = ids.select(1, i).clamp_min(0).to(torch::kLong);               // [R, k]
      const auto theirs = obs.gather(1, index.unsqueeze(2).expand({R, k, obs_dim_}));  // [R, k, O]
      const auto members = torch::cat({records, theirs}, 2) * present.unsqueeze(2);
      const auto phi = g.encoder->forward(members.reshape({R * k, -1})).reshape({R, k, -1});
      const auto flag = members.select(2, S - 1);
      const auto pooled = (phi * flag.unsqueeze(2)).sum(1) / flag.sum(1, true).clamp_min(1);
      out.push_back(g.head->forward(torch::cat({own, pooled}, 1)).squeeze(1));
      continue;
    }
    std::vector<torch::Tensor> parts{own};
    if (value_input_ == ValueInput::kJoint)
      for (int other = 0; other < n_; ++other)
        if (other != i) parts.push_back(obs.select(1, other));
    if (cfg_.agent_id) parts.push_back(torch::eye(n_)[i].unsqueeze(0).expand({R, n_}));
    out.push_back(g.value->forward(torch::cat(parts, 1)).squeeze(1));
  }
  return torch::stack(out, 1);
}

void ReferencePpo::update(PpoRollout r, const std::vector<std::vector<std::vector<std::int64_t>>>& minibatches) {
  const std::int64_t T = r.steps, B = r.envs, n = n_, O = obs_dim_, A = act_dim_;
  const auto G = static_cast<std::int64_t>(groups_.size());
  // --- GAE: backwards over the steps, every env and agent at once ---
  const auto reward = from(r.reward, {T, B, n});
  const auto value = from(r.value, {T + 1, B, n});
  const auto final_value = from(r.final_value, {T, B, n});
  std::vector<float> term(r.terminated.begin(), r.terminated.end()), trunc(r.truncated.begin(), r.truncated.end());
  const auto terminated = from(term, {T, B}).unsqueeze(2), truncated = from(trunc, {T, B}).unsqueeze(2);
  auto advantages = torch::zeros({T, B, n});
  auto last = torch::zeros({B, n});
  for (std::int64_t t = T - 1; t >= 0; --t) {
    const auto done = torch::clamp_max(terminated[t] + truncated[t], 1.0);
    // the next value: 0 after a terminal step, V(final obs) after a truncated one
    const auto next = value[t + 1] * (1 - done) + final_value[t] * truncated[t];
    const auto delta = reward[t] + cfg_.gamma * next - value[t];
    last = delta + cfg_.gamma * cfg_.gae_lambda * (1 - done) * last;
    advantages[t] = last;
  }
  const auto returns = advantages + value.slice(0, 0, T);  // [T, B, n]
  // --- ValueNorm, once per rollout, per value group ---
  for (std::int64_t g = 0; g < G; ++g) {
    const auto x = (G == 1 ? returns : returns.select(2, g)).to(torch::kFloat64);
    const double beta = ValueNorm::kBeta;
    norm_mean_[g] = beta * norm_mean_[g] + (1 - beta) * x.mean().item<double>();
    norm_mean_sq_[g] = beta * norm_mean_sq_[g] + (1 - beta) * x.pow(2).mean().item<double>();
    norm_debias_[g] = beta * norm_debias_[g] + (1 - beta);
  }
  auto adv = advantages;
  if (cfg_.advantage_norm) adv = (adv - adv.mean()) / (adv.std() + 1e-5);
  // --- the rollout as [T B, n, ...] for the minibatches ---
  const auto obs = from(r.obs, {T + 1, B, n, O}).slice(0, 0, T).reshape({T * B, n, O});
  const auto ids = r.records > 0 ? torch::from_blob(r.ids.data(), {(T + 1) * B, n, r.records}, torch::kInt32)
                                       .slice(0, 0, T * B).clone()
                                 : torch::Tensor();
  const auto pre = from(r.pre, {T * B, n, A}), eps = from(r.eps, {T * B, n, A});
  const auto logp_old = from(r.logp, {T * B, n}), v_old = from(r.value_raw, {T * B, n});
  const auto adv_flat = adv.reshape({T * B, n}), ret_flat = returns.reshape({T * B, n});

  for (const auto& epoch : minibatches)
    for (const auto& steps : epoch) {
      const auto idx = torch::tensor(steps, torch::kLong);
      const auto o = obs.index_select(0, idx), x = pre.index_select(0, idx), e = eps.index_select(0, idx);
      const auto lp_old = logp_old.index_select(0, idx), a = adv_flat.index_select(0, idx);
      const auto ret = ret_flat.index_select(0, idx), vo = v_old.index_select(0, idx);
      const auto id = ids.defined() ? ids.index_select(0, idx) : ids;
      const auto R = o.size(0);
      for (std::int64_t g = 0; g < G; ++g) {
        auto& grp = groups_[g];
        // the agents this group's network serves: all (shared), or agent g
        const auto agents = G == 1 ? torch::arange(n) : torch::tensor({g});
        // --- policy ---
        const auto input = policy_input(o).index_select(1, agents);  // [R, m, D]
        const auto mu = grp.policy_pre->forward(input.reshape({-1, input.size(2)})).reshape({R, -1, A});
        const auto std_dev = grp.log_std.exp();
        const auto xs = x.index_select(1, agents);
        const auto log_prob =
            (-0.5 * ((xs - mu) / std_dev).pow(2) - grp.log_std - 0.5 * std::log(2 * M_PI)).sum(2);
        const auto ratio = (log_prob - lp_old.index_select(1, agents)).exp();
        const auto as = a.index_select(1, agents);
        const auto surrogate = torch::min(ratio * as, torch::clamp(ratio, 1 - cfg_.clip, 1 + cfg_.clip) * as);
        // the squashed Gaussian's entropy on the rollout's draws: -log pi(tanh(mu + sigma eps))
        const auto es = e.index_select(1, agents);
        const auto xt = mu + std_dev * es;
        const auto log_gauss = (-0.5 * es.pow(2) - grp.log_std - 0.5 * std::log(2 * M_PI)).sum(2);
        const auto log_jacobian = (2 * (std::log(2.0) - xt - torch::nn::functional::softplus(-2 * xt))).sum(2);
        const auto entropy = -(log_gauss - log_jacobian);
        const auto policy_loss = -surrogate.mean() - cfg_.entropy_coef * entropy.mean();
        grp.policy_adam->zero_grad();
        policy_loss.backward();
        auto policy_params = grp.policy_pre->parameters();
        policy_params.push_back(grp.log_std);
        if (cfg_.max_grad_norm > 0) torch::nn::utils::clip_grad_norm_(policy_params, cfg_.max_grad_norm);
        grp.policy_adam->step();
        {
          torch::NoGradGuard no_grad;
          grp.log_std.clamp_(cfg_.log_std_min, cfg_.log_std_max);
        }
        // --- value ---
        const auto v = value_of(grp, o, id, agents);  // [R, m]
        auto target = ret.index_select(1, agents);
        if (cfg_.value_norm) {
          const auto [mean, var] = value_norm(static_cast<int>(g));
          target = ((target.to(torch::kFloat64) - mean) / std::sqrt(var)).to(torch::kFloat32);
        }
        const auto old = vo.index_select(1, agents);
        auto value_loss = huber(target - v, cfg_.huber_delta);
        if (cfg_.value_clip > 0) {
          const auto clipped = old + torch::clamp(v - old, -cfg_.value_clip, cfg_.value_clip);
          value_loss = torch::max(value_loss, huber(target - clipped, cfg_.huber_delta));
        }
        const auto loss = cfg_.value_coef * value_loss.mean();
        grp.value_adam->zero_grad();
        loss.backward();
        std::vector<torch::Tensor> value_params;
        for (auto& group : grp.value_adam->param_groups())
          for (auto& p : group.params()) value_params.push_back(p);
        if (cfg_.max_grad_norm > 0) torch::nn::utils::clip_grad_norm_(value_params, cfg_.max_grad_norm);
        grp.value_adam->step();
      }
    }
}

}  // namespace spa
