#include "learn/learn_config.hpp"

#include <algorithm>
#include <cmath>

#include <sstream>
#include <stdexcept>

namespace spa {

namespace {

const std::initializer_list<std::pair<const char*, BaseLearner>> kBaseLearnerNames = {
    {"maddpg", BaseLearner::kMaddpg}, {"matd3", BaseLearner::kMatd3}};
const std::initializer_list<std::pair<const char*, CriticTarget>> kCriticTargetNames = {
    {"maddpg", CriticTarget::kMaddpg}, {"spa", CriticTarget::kSpa}};
const std::initializer_list<std::pair<const char*, ActorLoss>> kActorLossNames = {
    {"maddpg", ActorLoss::kMaddpg}, {"dac", ActorLoss::kDac}, {"naive", ActorLoss::kNaive}};
const std::initializer_list<std::pair<const char*, MuReference>> kMuReferenceNames = {
    {"own", MuReference::kOwn}, {"all", MuReference::kAll}};

const std::initializer_list<std::pair<const char*, NetworkKind>> kNetworkKindNames = {
    {"mlp", NetworkKind::kMlp}, {"set", NetworkKind::kSet}};

const std::initializer_list<std::pair<const char*, NoiseType>> kNoiseTypeNames = {
    {"gaussian", NoiseType::kGaussian}, {"ou", NoiseType::kOu}};

struct Preset {
  const char* name;
  BaseLearner base;
  CriticTarget critic_target;
  ActorLoss actor_loss;
};

// bc keeps the flags of spa-marl: they are unused by behaviour cloning
const Preset kPresets[] = {
    {"maddpg", BaseLearner::kMaddpg, CriticTarget::kMaddpg, ActorLoss::kMaddpg},
    {"spa-marl", BaseLearner::kMaddpg, CriticTarget::kSpa, ActorLoss::kDac},
    {"spa-marl-actor", BaseLearner::kMaddpg, CriticTarget::kMaddpg, ActorLoss::kDac},
    {"spa-marl-critic", BaseLearner::kMaddpg, CriticTarget::kSpa, ActorLoss::kMaddpg},
    {"naive-spa", BaseLearner::kMaddpg, CriticTarget::kSpa, ActorLoss::kNaive},
    {"matd3", BaseLearner::kMatd3, CriticTarget::kMaddpg, ActorLoss::kMaddpg},
    {"spa-matd3", BaseLearner::kMatd3, CriticTarget::kSpa, ActorLoss::kDac},
    {"bc", BaseLearner::kMaddpg, CriticTarget::kSpa, ActorLoss::kDac},
};

const Preset* find_preset(const std::string& algo) {
  for (const auto& p : kPresets)
    if (algo == p.name) return &p;
  return nullptr;
}

std::string algo_list() {
  std::string out;
  for (const auto& name : algo_names()) out += (out.empty() ? "" : " | ") + name;
  return out;
}

std::string widths(const std::vector<int>& v) {
  std::ostringstream s;
  s << "[";
  for (std::size_t k = 0; k < v.size(); ++k) s << (k ? ", " : "") << v[k];
  s << "]";
  return s.str();
}

void validate_hidden(const std::vector<int>& hidden, const char* field) {
  bool ok = !hidden.empty();
  for (int w : hidden) ok = ok && w > 0 && w <= 4096;
  require(ok, field, widths(hidden), "a non-empty list of widths in [1, 4096]");
}

}  // namespace

const std::vector<std::string>& algo_names() {
  // the presets in their table's order, then custom (the flags as given)
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& p : kPresets) out.emplace_back(p.name);
    out.emplace_back("custom");
    return out;
  }();
  return names;
}

std::vector<std::string> rl_preset_names() {
  std::vector<std::string> out;
  for (const auto& p : kPresets) {
    LearnerConfig c;
    c.algo = p.name;
    if (!is_behaviour_cloning(c)) out.emplace_back(p.name);
  }
  return out;
}

void apply_algo_preset(const std::string& algo, LearnerConfig& cfg) {
  if (algo == "custom") {
    cfg.algo = algo;
    return;
  }
  const Preset* p = find_preset(algo);
  if (!p)
    throw std::invalid_argument("invalid learner.algo = \"" + algo + "\": expected one of " +
                                algo_list());
  cfg.algo = algo;
  cfg.base = p->base;
  cfg.critic_target = p->critic_target;
  cfg.actor_loss = p->actor_loss;
}

bool is_behaviour_cloning(const LearnerConfig& cfg) { return cfg.algo == "bc"; }

const char* base_learner_name(BaseLearner v) { return enum_name(v, kBaseLearnerNames); }
const char* critic_target_name(CriticTarget v) { return enum_name(v, kCriticTargetNames); }
const char* actor_loss_name(ActorLoss v) { return enum_name(v, kActorLossNames); }
const char* mu_reference_name(MuReference v) { return enum_name(v, kMuReferenceNames); }
const char* network_kind_name(NetworkKind v) { return enum_name(v, kNetworkKindNames); }
const char* noise_type_name(NoiseType v) { return enum_name(v, kNoiseTypeNames); }

void LearnerConfig::validate() const {
  const bool known = algo == "custom" || find_preset(algo);
  require(known, "learner.algo", "\"" + algo + "\"", "one of " + algo_list());
  if (const Preset* p = find_preset(algo); p && algo != "bc") {
    const std::string why = std::string("what learner.algo = ") + algo +
                            " implies (set learner.algo = custom to combine the flags freely)";
    require(base == p->base, "learner.base", base_learner_name(base),
            std::string(base_learner_name(p->base)) + ", " + why);
    require(critic_target == p->critic_target, "learner.critic_target",
            critic_target_name(critic_target), std::string(critic_target_name(p->critic_target)) +
                                                   ", " + why);
    require(actor_loss == p->actor_loss, "learner.actor_loss", actor_loss_name(actor_loss),
            std::string(actor_loss_name(p->actor_loss)) + ", " + why);
  }
  validate_hidden(actor_hidden, "learner.actor_hidden");
  validate_hidden(critic_hidden, "learner.critic_hidden");
  validate_hidden(set_encoder, "learner.set_encoder");
  require(actor_lr > 0 && actor_lr < 1, "learner.actor_lr", actor_lr, "a number in (0, 1)");
  require(critic_lr > 0 && critic_lr < 1, "learner.critic_lr", critic_lr, "a number in (0, 1)");
  require(adam_beta1 >= 0 && adam_beta1 < 1, "learner.adam_beta1", adam_beta1, "a number in [0, 1)");
  require(adam_beta2 >= 0 && adam_beta2 < 1, "learner.adam_beta2", adam_beta2, "a number in [0, 1)");
  require(adam_eps > 0, "learner.adam_eps", adam_eps, "a positive number");
  require(gamma >= 0 && gamma <= 1, "learner.gamma", gamma, "a number in [0, 1]");
  require(tau > 0 && tau <= 1, "learner.tau", tau, "a number in (0, 1]");
  require(batch_size >= 1, "learner.batch_size", batch_size, "an integer >= 1");
  require(buffer_capacity >= batch_size, "learner.buffer_capacity", buffer_capacity,
          "an integer >= learner.batch_size = " + std::to_string(batch_size));
  require(update_every >= 1, "learner.update_every", update_every, "an integer >= 1");
  require(warmup_transitions >= batch_size, "learner.warmup_transitions", warmup_transitions,
          "an integer >= learner.batch_size = " + std::to_string(batch_size) +
              " (a mini-batch needs that many stored transitions)");
  require(warmup_transitions <= buffer_capacity, "learner.warmup_transitions", warmup_transitions,
          "an integer <= learner.buffer_capacity = " + std::to_string(buffer_capacity));
  require(noise_type == NoiseType::kGaussian || noise_type == NoiseType::kOu, "learner.noise_type",
          static_cast<int>(noise_type), "gaussian | ou");
  require(ou_theta > 0 && ou_theta <= 1, "learner.ou_theta", ou_theta, "a number in (0, 1]");
  require(noise_sigma >= 0, "learner.noise_sigma", noise_sigma, "a number >= 0");
  require(noise_decay > 0 && noise_decay <= 1, "learner.noise_decay", noise_decay,
          "a number in (0, 1]");
  require(noise_sigma_min >= 0 && noise_sigma_min <= noise_sigma, "learner.noise_sigma_min",
          noise_sigma_min, "a number in [0, learner.noise_sigma]");
  if (angle_component)
    require(*angle_component >= -1, "learner.angle_component", *angle_component,
            "an action index, -1 for none, or \"auto\" (the env's declared one)");
  require(base == BaseLearner::kMaddpg || base == BaseLearner::kMatd3, "learner.base",
          static_cast<int>(base), "maddpg | matd3");
  require(std::isfinite(target_noise_sigma) && target_noise_sigma >= 0, "learner.target_noise_sigma",
          target_noise_sigma, "a finite number >= 0 (0 = no target-policy smoothing)");
  require(std::isfinite(target_noise_clip) && target_noise_clip >= 0, "learner.target_noise_clip",
          target_noise_clip, "a finite number >= 0");
  require(policy_delay >= 1, "learner.policy_delay", policy_delay,
          "an integer >= 1 (critic updates per actor update; 1 = no delay)");
  require(grad_clip_norm >= 0, "learner.grad_clip_norm", grad_clip_norm, "a number >= 0 (0 = off)");
  require(preact_penalty >= 0, "learner.preact_penalty", preact_penalty, "a number >= 0 (0 = off)");
}

void TrainConfig::validate() const {
  require(episodes >= 1 && episodes < (std::int64_t{1} << 32), "train.episodes", episodes,
          "an integer in [1, 2^32)");
  require(env_steps >= 0, "train.env_steps", env_steps, "an integer >= 0 (0 = no budget in env steps)");
  require(seed < (std::uint64_t{1} << 30), "train.seed", seed,
          "an integer in [0, 2^30) (training episode seeds are 2^62 | seed << 32 | episode)");
  require(eval_every >= 0, "train.eval_every", eval_every, "an integer >= 0 (0 = never)");
  require(eval_episodes >= 1, "train.eval_episodes", eval_episodes, "an integer >= 1");
  require(eval_seed_base + static_cast<std::uint64_t>(eval_episodes) < (std::uint64_t{1} << 62),
          "train.eval_seed_base", eval_seed_base,
          "a base with eval_seed_base + eval_episodes < 2^62 (training seeds have bit 62 set)");
  require(save_every >= 0, "train.save_every", save_every, "an integer >= 0 (0 = at the end only)");
  require(threads >= 1 && threads <= 256, "train.threads", threads, "an integer in [1, 256]");
  require(progress_window >= 1, "train.progress_window", progress_window, "an integer >= 1");
  require(bc_episodes >= 1 && bc_episodes < (std::int64_t{1} << 32), "train.bc_episodes",
          bc_episodes, "an integer in [1, 2^32)");
  require(bc_iterations >= 0, "train.bc_iterations", bc_iterations, "an integer >= 0");
  require(bc_eval_every >= 0, "train.bc_eval_every", bc_eval_every, "an integer >= 0 (0 = never)");
  require(bc_save_every >= 0, "train.bc_save_every", bc_save_every,
          "an integer >= 0 (0 = at the end only)");
  // which names are priors depends on the env: the experiment checks train.prior against its entry
  require(!prior.empty(), "train.prior", prior, "the name of one of the env's priors");
}

void to_json(Json& j, const LearnerConfig& c) {
  j = Json{{"algo", c.algo},
           {"base", base_learner_name(c.base)},
           {"critic_target", critic_target_name(c.critic_target)},
           {"actor_loss", actor_loss_name(c.actor_loss)},
           {"mu_reference", mu_reference_name(c.mu_reference)},
           {"actor_hidden", c.actor_hidden},
           {"critic_hidden", c.critic_hidden},
           {"network", network_kind_name(c.network)},
           {"set_encoder", c.set_encoder},
           {"actor_lr", c.actor_lr},
           {"critic_lr", c.critic_lr},
           {"adam_beta1", c.adam_beta1},
           {"adam_beta2", c.adam_beta2},
           {"adam_eps", c.adam_eps},
           {"gamma", c.gamma},
           {"tau", c.tau},
           {"batch_size", c.batch_size},
           {"buffer_capacity", c.buffer_capacity},
           {"update_every", c.update_every},
           {"warmup_transitions", c.warmup_transitions},
           {"noise_type", noise_type_name(c.noise_type)},
           {"noise_sigma", c.noise_sigma},
           {"noise_decay", c.noise_decay},
           {"noise_sigma_min", c.noise_sigma_min},
           {"ou_theta", c.ou_theta},
           {"angle_component", auto_json(c.angle_component)},
           {"target_noise_sigma", c.target_noise_sigma},
           {"target_noise_clip", c.target_noise_clip},
           {"policy_delay", c.policy_delay},
           {"grad_clip_norm", c.grad_clip_norm},
           {"preact_penalty", c.preact_penalty},
           {"log_q_mu", c.log_q_mu}};
}

void from_json(const Json& j, LearnerConfig& c) {
  ConfigReader r(j, "learner");
  r.field("algo", c.algo);
  // a preset supplies the flags the JSON leaves out; flags it names are read over it
  if (j.contains("algo") && c.algo != "custom") {
    if (!find_preset(c.algo))
      throw std::invalid_argument("invalid learner.algo = \"" + c.algo + "\": expected one of " +
                                  algo_list());
    apply_algo_preset(c.algo, c);
  }
  r.enum_field("base", c.base, kBaseLearnerNames)
      .enum_field("critic_target", c.critic_target, kCriticTargetNames)
      .enum_field("actor_loss", c.actor_loss, kActorLossNames)
      .enum_field("mu_reference", c.mu_reference, kMuReferenceNames)
      .field("actor_hidden", c.actor_hidden)
      .field("critic_hidden", c.critic_hidden)
      .enum_field("network", c.network, kNetworkKindNames)
      .field("set_encoder", c.set_encoder)
      .field("actor_lr", c.actor_lr)
      .field("critic_lr", c.critic_lr)
      .field("adam_beta1", c.adam_beta1)
      .field("adam_beta2", c.adam_beta2)
      .field("adam_eps", c.adam_eps)
      .field("gamma", c.gamma)
      .field("tau", c.tau)
      .field("batch_size", c.batch_size)
      .field("buffer_capacity", c.buffer_capacity)
      .field("update_every", c.update_every)
      .field("warmup_transitions", c.warmup_transitions)
      .enum_field("noise_type", c.noise_type, kNoiseTypeNames)
      .field("noise_sigma", c.noise_sigma)
      .field("noise_decay", c.noise_decay)
      .field("noise_sigma_min", c.noise_sigma_min)
      .field("ou_theta", c.ou_theta)
      .auto_field("angle_component", c.angle_component)
      .field("target_noise_sigma", c.target_noise_sigma)
      .field("target_noise_clip", c.target_noise_clip)
      .field("policy_delay", c.policy_delay)
      .field("grad_clip_norm", c.grad_clip_norm)
      .field("preact_penalty", c.preact_penalty)
      .field("log_q_mu", c.log_q_mu);
  r.finish();
}

void to_json(Json& j, const TrainConfig& c) {
  j = Json{{"episodes", c.episodes},
           {"env_steps", c.env_steps},
           {"seed", c.seed},
           {"eval_every", c.eval_every},
           {"eval_episodes", c.eval_episodes},
           {"eval_seed_base", c.eval_seed_base},
           {"save_every", c.save_every},
           {"threads", c.threads},
           {"progress_window", c.progress_window},
           {"bc_episodes", c.bc_episodes},
           {"bc_iterations", c.bc_iterations},
           {"bc_eval_every", c.bc_eval_every},
           {"bc_save_every", c.bc_save_every},
           {"prior", c.prior}};
}

void from_json(const Json& j, TrainConfig& c) {
  ConfigReader r(j, "train");
  r.field("episodes", c.episodes)
      .field("env_steps", c.env_steps)
      .field("seed", c.seed)
      .field("eval_every", c.eval_every)
      .field("eval_episodes", c.eval_episodes)
      .field("eval_seed_base", c.eval_seed_base)
      .field("save_every", c.save_every)
      .field("threads", c.threads)
      .field("progress_window", c.progress_window)
      .field("bc_episodes", c.bc_episodes)
      .field("bc_iterations", c.bc_iterations)
      .field("bc_eval_every", c.bc_eval_every)
      .field("bc_save_every", c.bc_save_every)
      .field("prior", c.prior);
  r.finish();
}

}  // namespace spa
