#pragma once
// Configuration of the learners (SPEC section 7) and of a training run. Plain structs whose
// defaults are the paper's hyper-parameters; no torch here, so the CLI can include this cheaply.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"
#include "spa/learn/algorithm_registry.hpp"

namespace spa {

/// The base learner SPA-MARL's two changes sit on.
enum class BaseLearner {
  kMaddpg,  ///< one critic per agent (SPEC 7)
  kMatd3,   ///< MATD3: twin critics (the minimum in the target), target-policy smoothing and
            ///< delayed actor updates (Fujimoto et al. 2018's TD3 per agent; Ackermann et al. 2019)
};

/// Which target the critic regresses on.
enum class CriticTarget {
  kMaddpg,  ///< y = r + gamma (1 - term) Q'(o', pi'(o'))                       (paper eq. 2)
  kSpa,     ///< y = r + gamma (1 - term) max(Q'(o', pi'(o')), Q'(o', mu_i, pi'_-i))  (eq. y^SPA)
};

/// Which loss the actor minimises.
enum class ActorLoss {
  kMaddpg,  ///< -Q(o, .. pi_i(o_i) ..)                                         (paper eq. 3)
  kDac,     ///< + alpha_i mean[ |pi_i - mu|^2 1{Q_mu > Q_pi} ]  (dynamic action cloning, eq. spawhole)
  kNaive,   ///< + alpha_i mean[ |pi_i - mu|^2 ]                  (L^naiveSPA)
};

/// Which actions Q_mu (the DAC mask's reference) uses.
enum class MuReference {
  kOwn,  ///< only agent i's action replaced by mu(o_i), the others from the buffer (SPEC default)
  kAll,  ///< every agent's action replaced by mu(o_j) (the paper's literal a_j = mu(o_j))
};

/// The shape of the actors and critics.
enum class NetworkKind {
  kMlp,  ///< per agent its own actor and critic MLP; the critic reads every agent's (o, a) (SPEC 7)
  kSet,  ///< one actor and one critic shared by all agents; the critic reads the agent's own
         ///< (o_i, a_i) and, through a permutation-invariant encoder (a per-neighbour MLP, mean
         ///< pooled over the neighbours present), each neighbour's record in o_i with that
         ///< neighbour's action: a network whose size does not depend on n (needs env.neighbours)
  kAttention,  ///< as kSet, but the critic attends over the neighbour records (MAAC, Iqbal and
               ///< Sha 2019): per head, a query from (o_i, a_i)'s encoding against each record's
               ///< key; a torch::nn network (learner.backend = torch)
};

/// Which runtime runs the networks: the learner, its losses and its update are the same code.
enum class Backend {
  kNative,  ///< libspa/nn's layers with their own backward passes and FlatAdam (the default)
  kTorch,   ///< torch::nn modules, autograd and torch::optim::Adam (libspa/learn_torch)
};

/// The exploration noise added to the actor's action in training.
enum class NoiseType {
  kGaussian,  ///< N(0, sigma^2), independent every step (SPEC 7)
  kOu,        ///< Ornstein-Uhlenbeck, DDPG's "random process N": x <- x - theta x + sigma N(0, 1),
              ///< per agent and component, restarted at 0 with every episode
};

struct LearnerConfig {
  /// The algorithm: a name of the registry (algorithm_registry.hpp): maddpg | spa-marl |
  /// spa-marl-actor | spa-marl-critic | naive-spa | matd3 | spa-matd3 | bc | mappo | ippo |
  /// custom; a DDPG-family preset fixes base / critic_target / actor_loss (custom: the flags are
  /// taken as given).
  std::string algo = "spa-marl";
  BaseLearner base = BaseLearner::kMaddpg;          ///< see BaseLearner
  CriticTarget critic_target = CriticTarget::kSpa;  ///< see CriticTarget
  ActorLoss actor_loss = ActorLoss::kDac;           ///< see ActorLoss
  MuReference mu_reference = MuReference::kOwn;     ///< see MuReference

  std::vector<int> actor_hidden = {64, 64, 64};   ///< hidden layer widths of each actor (tanh)
  std::vector<int> critic_hidden = {64, 64, 64};  ///< hidden layer widths of each critic (tanh)
  NetworkKind network = NetworkKind::kMlp;        ///< `mlp`, `set` or `attention` (see NetworkKind)
  /// set, attention: widths of the critic's per-neighbour encoder (tanh after every layer); the
  /// last is the width of the pooled neighbour summary the critic's MLP reads beside (o_i, a_i)
  std::vector<int> set_encoder = {64};
  /// attention: heads; each attends in set_encoder.back() / heads dimensions (MAAC uses 4)
  int attention_heads = 4;
  Backend backend = Backend::kNative;             ///< `native` or `torch` (see Backend)

  double actor_lr = 1e-3;    ///< Adam learning rate of the actors, per update
  double critic_lr = 1e-3;   ///< Adam learning rate of the critics, per update
  /// The learning rates' linear decay over the budget: actor_lr and critic_lr fall linearly to
  /// this fraction of themselves at the end of train.episodes (or train.env_steps when that is
  /// set and ends first); 1 = constant (SPEC 7)
  double lr_decay_to = 1.0;
  double adam_beta1 = 0.9;   ///< Adam first-moment decay, dimensionless
  double adam_beta2 = 0.999; ///< Adam second-moment decay, dimensionless
  double adam_eps = 1e-8;    ///< Adam denominator epsilon, dimensionless

  double gamma = 0.95;  ///< discount per env step, dimensionless
  double tau = 0.0004;  ///< soft target update rate per update, dimensionless

  int batch_size = 32;             ///< transitions per agent mini-batch (each agent samples its own)
  int buffer_capacity = 300000;    ///< replay capacity, transitions (all agents of one step = 1)
  int update_every = 4;            ///< env steps between two updates of every agent
  int warmup_transitions = 1000;   ///< transitions stored before the first update

  NoiseType noise_type = NoiseType::kGaussian;  ///< `gaussian` or `ou` (see NoiseType)
  double noise_sigma = 0.1;       ///< std of the Gaussian noise (ou: of its increments) on u, normalised units
  double noise_decay = 1.0;       ///< sigma multiplier per training episode (1 = constant)
  double noise_sigma_min = 0.0;   ///< floor of the decayed sigma, normalised units
  double ou_theta = 0.15;         ///< ou: mean reversion per env step (DDPG's 0.15), in (0, 1]

  /// Index of the periodic action component (the angle u1 = phi / pi of env.action_mode =
  /// polar, SPEC 2): its exploration noise wraps and its difference in the cloning distance is
  /// wrapped modulo 2 into [-1, 1); -1: none. "auto" (nullopt, the default): the one the env's
  /// action spec declares (BoxSpec::periodic; env.action_mode sets it), which the trainer puts
  /// here; a number given must equal it. A Learner built directly takes it as given (nullopt:
  /// none).
  std::optional<int> angle_component;

  // matd3 only (TD3's defaults, in the normalised action units)
  double target_noise_sigma = 0.2;  ///< std of the noise added to pi'(o') in the critic target
  double target_noise_clip = 0.5;   ///< that noise is clipped to [-c, c] before it is added
  int policy_delay = 2;             ///< critic updates per actor and target-network update

  double grad_clip_norm = 0.0;    ///< max global gradient norm per agent and network; 0 = off
  double preact_penalty = 0.0;    ///< coef x mean square of the actor's pre-tanh output; 0 = off
  /// Diagnostic: also evaluate Q_i with the sub-optimal policy's action mu(o_i) in agent i's
  /// slot under the maddpg and naive actor losses (dac always does), for train.csv's q_mu
  /// column: "Q of moving" (mu is the APF controller) beside q_pi. One more critic forward of
  /// n x batch rows per update; nothing learnt changes.
  bool log_q_mu = false;

  /// Throws std::invalid_argument naming "learner.<field>", its value and what was expected.
  void validate() const;
  /// The reference table's rows of section "learner" (its fields' keys, units, checks and help
  /// are declared once, in learn_config.cpp; this config's values as the defaults).
  std::vector<FieldRow> fields() const;
};

struct TrainConfig {
  std::int64_t episodes = 200000;  ///< E, training episodes (RL algos; BC uses bc_episodes)
  /// A budget in env steps besides E (RL algos): training ends with the episode during which
  /// the env-step count reaches it, or after E episodes, whichever comes first. 0: none. At
  /// larger n episodes are shorter, so equal budgets in steps compare equal transitions.
  std::int64_t env_steps = 0;
  std::uint64_t seed = 0;          ///< run seed, < 2^30: networks, noise, sampling, episode seeds
  int eval_every = 1000;           ///< training episodes between two evaluations (0 = never)
  int eval_episodes = 100;         ///< episodes of each periodic evaluation
  /// Periodic evaluation k uses seeds eval_seed_base + k, distinct from the final evaluation's
  /// default base (1e9) and, being < 2^62, from every training seed (bit 62 set).
  std::uint64_t eval_seed_base = 2'000'000'000ULL;
  int save_every = 10000;          ///< training episodes between two periodic checkpoints (0 = end only)
  int threads = 1;                 ///< evaluation threads (and the torch backend's intra-op threads)
  int progress_window = 100;       ///< episodes in the progress callback's recent means
  int bc_episodes = 8000;          ///< BC: episodes of mu collected into the buffer
  std::int64_t bc_iterations = 1000000;  ///< BC: regression iterations (one batch per agent each)
  int bc_eval_every = 10000;       ///< BC: iterations between two evaluations (0 = never)
  int bc_save_every = 100000;      ///< BC: iterations between two periodic checkpoints (0 = end only)
  /// the sub-optimal policy mu that SPA-MARL's targets and BC's data come from, one of the env's
  /// priors (its registry entry's): for flocking apf (the paper's), boids or olfati-saber (the
  /// paper's future work; docs/priors.md); an env's defaults may name another
  std::string prior = "apf";
  /// write TensorBoard event files under RUN/tb (docs/learners.md, "TensorBoard")
  bool tensorboard = true;

  /// Throws std::invalid_argument naming "train.<field>", its value and what was expected.
  void validate() const;
  /// The reference table's rows of section "train" (declared in learn_config.cpp).
  std::vector<FieldRow> fields() const;
};

/// The DDPG family's presets (the registry's, algorithm_registry.hpp), in the table's order:
/// what the learner's tests check against the autograd reference, so that a new preset cannot
/// escape them.
std::vector<std::string> rl_preset_names();

/// Sets cfg.algo, and the flags the registry's entry fixes (SPEC 7 mapping, base maddpg):
///   maddpg: maddpg/maddpg; spa-marl: spa/dac; spa-marl-actor: maddpg/dac;
///   spa-marl-critic: spa/maddpg; naive-spa: spa/naive (SPA-MARL with the
///   mask removed); bc: spa/dac, unused; custom and the PPO family: unchanged. Base matd3:
///   matd3: maddpg/maddpg; spa-matd3: spa/dac.
/// Throws std::invalid_argument listing the registry's algorithms.
void apply_algo_preset(const std::string& algo, LearnerConfig& cfg);

/// The kind of run that trains cfg.algo (the registry's; off-policy for a name it lacks).
RunKind run_kind(const LearnerConfig& cfg);
/// True for the algos trained by behaviour cloning instead of the RL loop.
bool is_behaviour_cloning(const LearnerConfig& cfg);
/// Hidden layer widths: a non-empty list in [1, 4096]; std::invalid_argument naming `field`.
void validate_hidden(const std::vector<int>& hidden, const char* field);
/// names joined by separator (" | " in messages).
std::string join_names(const std::vector<std::string>& names, const char* separator = " | ");

/// JSON round trip; from_json rejects unknown keys and wrong types (sections "learner", "train").
/// Reading a preset `algo` also sets the flags it implies unless the JSON names them too (then
/// validate() reports a conflict).
void to_json(Json& j, const LearnerConfig& c);
void from_json(const Json& j, LearnerConfig& c);
void to_json(Json& j, const TrainConfig& c);
void from_json(const Json& j, TrainConfig& c);

const char* base_learner_name(BaseLearner v);
const char* critic_target_name(CriticTarget v);
const char* actor_loss_name(ActorLoss v);
const char* mu_reference_name(MuReference v);
const char* noise_type_name(NoiseType v);
const char* network_kind_name(NetworkKind v);
const char* backend_name(Backend v);
/// One actor and one critic for every agent (learner.network set or attention).
inline bool shared_networks(const LearnerConfig& c) { return c.network != NetworkKind::kMlp; }

}  // namespace spa
