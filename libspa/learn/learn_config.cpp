#include "spa/learn/learn_config.hpp"

#include "spa/core/config_fields.hpp"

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
    {"mlp", NetworkKind::kMlp}, {"set", NetworkKind::kSet}, {"attention", NetworkKind::kAttention}};
const std::initializer_list<std::pair<const char*, Backend>> kBackendNames = {
    {"native", Backend::kNative}, {"torch", Backend::kTorch}};

const std::initializer_list<std::pair<const char*, NoiseType>> kNoiseTypeNames = {
    {"gaussian", NoiseType::kGaussian}, {"ou", NoiseType::kOu}};

// the flags a DDPG-family preset fixes, from the registry's names of them
struct Preset {
  BaseLearner base;
  CriticTarget critic_target;
  ActorLoss actor_loss;
};

template <class E>
E enum_from_name(const char* name, std::initializer_list<std::pair<const char*, E>> names) {
  for (const auto& [n, v] : names)
    if (std::string(n) == name) return v;
  throw std::logic_error(std::string("the algorithm registry names an unknown flag value '") + name + "'");
}

std::optional<Preset> preset_of(const AlgorithmEntry& e) {
  if (!e.ddpg) return std::nullopt;
  return Preset{enum_from_name(e.ddpg->base, kBaseLearnerNames),
                enum_from_name(e.ddpg->critic_target, kCriticTargetNames),
                enum_from_name(e.ddpg->actor_loss, kActorLossNames)};
}

std::string algo_list() { return join_names(algorithm_names()); }

std::string widths(const std::vector<int>& v) {
  std::ostringstream s;
  s << "[";
  for (std::size_t k = 0; k < v.size(); ++k) s << (k ? ", " : "") << v[k];
  s << "]";
  return s.str();
}

}  // namespace

void validate_hidden(const std::vector<int>& hidden, const char* field) {
  bool ok = !hidden.empty();
  for (int w : hidden) ok = ok && w > 0 && w <= 4096;
  require(ok, field, widths(hidden), "a non-empty list of widths in [1, 4096]");
}

std::string join_names(const std::vector<std::string>& names, const char* separator) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "" : separator) + name;
  return out;
}

std::vector<std::string> rl_preset_names() {
  // the DDPG family's presets (custom fixes no flags, and is no preset)
  std::vector<std::string> out;
  for (const auto& e : algorithms())
    if (e.family == "ddpg" && e.ddpg) out.push_back(e.name);
  return out;
}

void apply_algo_preset(const std::string& algo, LearnerConfig& cfg) {
  const AlgorithmEntry& e = algorithm_entry(algo);  // names the registry's algorithms otherwise
  cfg.algo = algo;
  if (const auto p = preset_of(e)) {
    cfg.base = p->base;
    cfg.critic_target = p->critic_target;
    cfg.actor_loss = p->actor_loss;
  }
}

bool is_behaviour_cloning(const LearnerConfig& cfg) { return run_kind(cfg) == RunKind::kBehaviourCloning; }

RunKind run_kind(const LearnerConfig& cfg) {
  return has_algorithm(cfg.algo) ? algorithm_entry(cfg.algo).kind : RunKind::kOffPolicy;
}

const char* base_learner_name(BaseLearner v) { return enum_name(v, kBaseLearnerNames); }
const char* critic_target_name(CriticTarget v) { return enum_name(v, kCriticTargetNames); }
const char* actor_loss_name(ActorLoss v) { return enum_name(v, kActorLossNames); }
const char* mu_reference_name(MuReference v) { return enum_name(v, kMuReferenceNames); }
const char* network_kind_name(NetworkKind v) { return enum_name(v, kNetworkKindNames); }
const char* backend_name(Backend v) { return enum_name(v, kBackendNames); }
const char* noise_type_name(NoiseType v) { return enum_name(v, kNoiseTypeNames); }

namespace {

bool open_unit(double x) { return x > 0 && x < 1; }
bool half_open_unit(double x) { return x >= 0 && x < 1; }
bool unit_closed(double x) { return x >= 0 && x <= 1; }
bool unit_upper(double x) { return x > 0 && x <= 1; }
bool positive_number(double x) { return x > 0; }
bool non_negative_number(double x) { return x >= 0; }
bool finite_non_negative(double x) { return std::isfinite(x) && x >= 0; }
bool at_least_one(double x) { return x >= 1; }
bool angle_index(double x) { return x >= -1; }
bool episode_count(double x) { return x >= 1 && x < 4294967296.0; }
bool seed_range(double x) { return x < 1073741824.0; }
bool thread_count(double x) { return x >= 1 && x <= 256; }

}  // namespace

// every field once: its key, unit, help and own check (core/config_fields.hpp); the checks that
// read two fields (a preset's flags, the buffer against the batch) are in validate()
template <>
struct FieldList<LearnerConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(Field{"algo", "", "the algorithm, a name of the registry (spa-cli train --help lists them)", kAnyValue},
          c.algo);
    visit(Field{"base", "", "the base learner: maddpg or matd3 (TD3's twin critics, smoothing, delay)", kAnyValue},
          enum_ref(c.base, kBaseLearnerNames));
    visit(Field{"critic_target", "", "maddpg: y = r + gamma Q'(o', pi'(o')); spa: the max over pi' and mu (SPEC 7)", kAnyValue},
          enum_ref(c.critic_target, kCriticTargetNames));
    visit(Field{"actor_loss", "", "maddpg: -Q; dac: -Q plus the masked cloning term; naive: the term unmasked", kAnyValue},
          enum_ref(c.actor_loss, kActorLossNames));
    visit(Field{"mu_reference", "", "own: mu's action in agent i's slot only; all: every agent's", kAnyValue},
          enum_ref(c.mu_reference, kMuReferenceNames));
    visit(Field{"actor_hidden", "", "hidden layer widths of each actor (tanh)", kAnyValue}, c.actor_hidden);
    visit(Field{"critic_hidden", "", "hidden layer widths of each critic (tanh)", kAnyValue}, c.critic_hidden);
    visit(Field{"network", "", "mlp (per-agent networks), set (one shared actor and a permutation-invariant critic) "
                "or attention (the set network's critic pooling by attention heads; torch backend)",
                kAnyValue},
          enum_ref(c.network, kNetworkKindNames));
    visit(Field{"set_encoder", "", "set, attention: widths of the critic's per-neighbour encoder; the last is the pooled width",
                kAnyValue},
          c.set_encoder);
    visit(Field{"attention_heads", "", "attention: heads, each over set_encoder.back() / heads dimensions",
                {at_least_one, "an integer >= 1"}},
          c.attention_heads);
    visit(Field{"backend", "", "native (this library's layers, the default) or torch (torch::nn, autograd, torch::optim::Adam)",
                kAnyValue},
          enum_ref(c.backend, kBackendNames));
    visit(Field{"actor_lr", "", "Adam learning rate of the actors, per update", {open_unit, "a number in (0, 1)"}},
          c.actor_lr);
    visit(Field{"critic_lr", "", "Adam learning rate of the critics, per update", {open_unit, "a number in (0, 1)"}},
          c.critic_lr);
    visit(Field{"lr_decay_to", "", "the learning rates fall linearly to this fraction of themselves over the budget; 1 = constant",
                {unit_upper, "a number in (0, 1] (1 = constant)"}},
          c.lr_decay_to);
    visit(Field{"adam_beta1", "", "Adam first-moment decay", {half_open_unit, "a number in [0, 1)"}}, c.adam_beta1);
    visit(Field{"adam_beta2", "", "Adam second-moment decay", {half_open_unit, "a number in [0, 1)"}}, c.adam_beta2);
    visit(Field{"adam_eps", "", "Adam denominator epsilon", {positive_number, "a positive number"}}, c.adam_eps);
    visit(Field{"gamma", "", "discount per env step", {unit_closed, "a number in [0, 1]"}}, c.gamma);
    visit(Field{"tau", "", "soft target update rate per update", {unit_upper, "a number in (0, 1]"}}, c.tau);
    visit(Field{"batch_size", "transitions", "per agent mini-batch (each agent samples its own)",
                {at_least_one, "an integer >= 1"}},
          c.batch_size);
    visit(Field{"buffer_capacity", "transitions", "replay capacity (all agents of one step = 1)", kAnyValue},
          c.buffer_capacity);
    visit(Field{"update_every", "env steps", "between two updates of every agent", {at_least_one, "an integer >= 1"}},
          c.update_every);
    visit(Field{"warmup_transitions", "transitions", "stored before the first update", kAnyValue}, c.warmup_transitions);
    visit(Field{"noise_type", "", "exploration noise: gaussian or ou (Ornstein-Uhlenbeck)", kAnyValue},
          enum_ref(c.noise_type, kNoiseTypeNames));
    visit(Field{"noise_sigma", "normalised units", "std of the Gaussian noise (ou: of its increments) on u",
                {non_negative_number, "a number >= 0"}},
          c.noise_sigma);
    visit(Field{"noise_decay", "", "sigma multiplier per training episode (1 = constant)",
                {unit_upper, "a number in (0, 1]"}},
          c.noise_decay);
    visit(Field{"noise_sigma_min", "normalised units", "floor of the decayed sigma", kAnyValue}, c.noise_sigma_min);
    visit(Field{"ou_theta", "per env step", "ou: mean reversion (DDPG's 0.15)", {unit_upper, "a number in (0, 1]"}},
          c.ou_theta);
    visit(Field{"angle_component", "", "the periodic action component, -1 for none; auto: the one the env declares",
                {angle_index, "an action index, -1 for none, or \"auto\" (the env's declared one)"}},
          c.angle_component);
    visit(Field{"target_noise_sigma", "normalised units", "matd3: std of the noise added to pi'(o') in the critic target",
                {finite_non_negative, "a finite number >= 0 (0 = no target-policy smoothing)"}},
          c.target_noise_sigma);
    visit(Field{"target_noise_clip", "normalised units", "matd3: that noise is clipped to [-c, c]",
                {finite_non_negative, "a finite number >= 0"}},
          c.target_noise_clip);
    visit(Field{"policy_delay", "updates", "matd3: critic updates per actor and target-network update",
                {at_least_one, "an integer >= 1 (critic updates per actor update; 1 = no delay)"}},
          c.policy_delay);
    visit(Field{"grad_clip_norm", "", "max global gradient norm per agent and network; 0 = off",
                {non_negative_number, "a number >= 0 (0 = off)"}},
          c.grad_clip_norm);
    visit(Field{"preact_penalty", "", "coef x mean square of the actor's pre-tanh output; 0 = off",
                {non_negative_number, "a number >= 0 (0 = off)"}},
          c.preact_penalty);
    visit(Field{"log_q_mu", "", "diagnostic: also log Q with mu's action in agent i's slot (train.csv q_mu)", kAnyValue},
          c.log_q_mu);
  }
};

template <>
struct FieldList<TrainConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(Field{"episodes", "episodes", "E, training episodes (RL algos; BC uses bc_episodes)",
                {episode_count, "an integer in [1, 2^32)"}},
          c.episodes);
    visit(Field{"env_steps", "env steps", "a budget besides E: training ends with the episode that reaches it; 0 = none",
                {non_negative_number, "an integer >= 0 (0 = no budget in env steps)"}},
          c.env_steps);
    visit(Field{"seed", "", "run seed: networks, noise, sampling, episode seeds",
                {seed_range, "an integer in [0, 2^30) (training episode seeds are 2^62 | seed << 32 | episode)"}},
          c.seed);
    visit(Field{"eval_every", "episodes", "training episodes between two evaluations (0 = never)",
                {non_negative_number, "an integer >= 0 (0 = never)"}},
          c.eval_every);
    visit(Field{"eval_episodes", "episodes", "of each periodic evaluation", {at_least_one, "an integer >= 1"}},
          c.eval_episodes);
    visit(Field{"eval_seed_base", "", "periodic evaluation k uses seeds eval_seed_base + k", kAnyValue}, c.eval_seed_base);
    visit(Field{"save_every", "episodes", "between two periodic checkpoints (0 = end only)",
                {non_negative_number, "an integer >= 0 (0 = at the end only)"}},
          c.save_every);
    visit(Field{"threads", "", "evaluation threads (and the torch backend's intra-op threads)",
                {thread_count, "an integer in [1, 256]"}},
          c.threads);
    visit(Field{"progress_window", "episodes", "in the progress line's recent means", {at_least_one, "an integer >= 1"}},
          c.progress_window);
    visit(Field{"bc_episodes", "episodes", "BC: episodes of mu collected into the buffer",
                {episode_count, "an integer in [1, 2^32)"}},
          c.bc_episodes);
    visit(Field{"bc_iterations", "iterations", "BC: regression iterations (one batch per agent each)",
                {non_negative_number, "an integer >= 0"}},
          c.bc_iterations);
    visit(Field{"bc_eval_every", "iterations", "BC: between two evaluations (0 = never)",
                {non_negative_number, "an integer >= 0 (0 = never)"}},
          c.bc_eval_every);
    visit(Field{"bc_save_every", "iterations", "BC: between two periodic checkpoints (0 = end only)",
                {non_negative_number, "an integer >= 0 (0 = at the end only)"}},
          c.bc_save_every);
    visit(Field{"prior", "", "the sub-optimal policy mu of SPA-MARL's targets and BC's data, one of the env's priors",
                kAnyValue},
          c.prior);
    visit(Field{"tensorboard", "", "write TensorBoard event files under RUN/tb (training scalars, evaluations, hparams)",
                kAnyValue},
          c.tensorboard);
  }
};

void LearnerConfig::validate() const {
  require(has_algorithm(algo), "learner.algo", "\"" + algo + "\"", "one of " + algo_list());
  const AlgorithmEntry& entry = algorithm_entry(algo);
  if (const auto p = preset_of(entry); p && entry.family == "ddpg") {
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
  check_fields(*this, "learner");
  // enums set by code rather than read by name
  require(noise_type == NoiseType::kGaussian || noise_type == NoiseType::kOu, "learner.noise_type",
          static_cast<int>(noise_type), "gaussian | ou");
  require(base == BaseLearner::kMaddpg || base == BaseLearner::kMatd3, "learner.base",
          static_cast<int>(base), "maddpg | matd3");
  require(buffer_capacity >= batch_size, "learner.buffer_capacity", buffer_capacity,
          "an integer >= learner.batch_size = " + std::to_string(batch_size));
  require(warmup_transitions >= batch_size, "learner.warmup_transitions", warmup_transitions,
          "an integer >= learner.batch_size = " + std::to_string(batch_size) +
              " (a mini-batch needs that many stored transitions)");
  require(warmup_transitions <= buffer_capacity, "learner.warmup_transitions", warmup_transitions,
          "an integer <= learner.buffer_capacity = " + std::to_string(buffer_capacity));
  require(noise_sigma_min >= 0 && noise_sigma_min <= noise_sigma, "learner.noise_sigma_min",
          noise_sigma_min, "a number in [0, learner.noise_sigma]");
  // the attention critic is a torch::nn network only
  require(network != NetworkKind::kAttention || backend == Backend::kTorch, "learner.network",
          network_kind_name(network),
          std::string("mlp or set under learner.backend = ") + backend_name(backend) +
              " (the attention network is the torch backend's: set learner.backend = torch)");
  require(network != NetworkKind::kAttention || set_encoder.back() % attention_heads == 0,
          "learner.attention_heads", attention_heads,
          "a divisor of learner.set_encoder's last width " + std::to_string(set_encoder.back()));
}

void TrainConfig::validate() const {
  check_fields(*this, "train");
  require(eval_seed_base + static_cast<std::uint64_t>(eval_episodes) < (std::uint64_t{1} << 62),
          "train.eval_seed_base", eval_seed_base,
          "a base with eval_seed_base + eval_episodes < 2^62 (training seeds have bit 62 set)");
  // which names are priors depends on the env: the experiment checks train.prior against its entry
  require(!prior.empty(), "train.prior", prior, "the name of one of the env's priors");
}

std::vector<FieldRow> LearnerConfig::fields() const { return field_rows(*this, "learner"); }
std::vector<FieldRow> TrainConfig::fields() const { return field_rows(*this, "train"); }

void to_json(Json& j, const LearnerConfig& c) { write_fields(c, j); }

void from_json(const Json& j, LearnerConfig& c) {
  ConfigReader r(j, "learner");
  r.field("algo", c.algo);
  // a preset supplies the flags the JSON leaves out; flags it names are read over it
  if (j.contains("algo") && c.algo != "custom") apply_algo_preset(c.algo, c);
  FieldList<LearnerConfig>::visit(c, [&r](const Field& f, auto&& v) { detail::read_field(r, f.key, v); });
  r.finish();
}

void to_json(Json& j, const TrainConfig& c) { write_fields(c, j); }

void from_json(const Json& j, TrainConfig& c) { read_fields(j, c, "train"); }

}  // namespace spa
