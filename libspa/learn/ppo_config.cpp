#include "spa/learn/ppo_config.hpp"

#include "spa/core/run_dir.hpp"
#include "spa/learn/learn_config.hpp"

#include <cmath>

namespace spa {

namespace {

bool at_least_one(double x) { return x >= 1; }
bool env_count(double x) { return x >= 1 && x <= 65536; }
bool open_unit(double x) { return x > 0 && x < 1; }
bool unit_closed(double x) { return x >= 0 && x <= 1; }
bool unit_upper(double x) { return x > 0 && x <= 1; }
bool positive_finite(double x) { return std::isfinite(x) && x > 0; }
bool non_negative_finite(double x) { return std::isfinite(x) && x >= 0; }
bool finite(double x) { return std::isfinite(x); }

}  // namespace

template <>
struct FieldList<PpoConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(Field{"num_envs", "envs", "B, environments stepped together in a rollout", {env_count, "an integer in [1, 65536]"}},
          c.num_envs);
    visit(Field{"rollout_steps", "env steps", "T, steps of every environment per rollout (one update each)",
                {at_least_one, "an integer >= 1"}},
          c.rollout_steps);
    visit(Field{"epochs", "", "E, passes over a rollout per update", {at_least_one, "an integer >= 1"}}, c.epochs);
    visit(Field{"minibatches", "", "M, minibatches per epoch (T B a multiple of M)", {at_least_one, "an integer >= 1"}},
          c.minibatches);
    visit(Field{"gamma", "", "discount per env step", {unit_closed, "a number in [0, 1]"}}, c.gamma);
    visit(Field{"gae_lambda", "", "GAE's lambda", {unit_upper, "a number in (0, 1]"}}, c.gae_lambda);
    visit(Field{"clip", "", "the surrogate's ratio clip epsilon", {open_unit, "a number in (0, 1)"}}, c.clip);
    visit(Field{"value_clip", "normalised value units", "the value loss's clip around the rollout's prediction; 0 = off",
                {non_negative_finite, "a finite number >= 0 (0 = off)"}},
          c.value_clip);
    visit(Field{"huber_delta", "normalised value units", "Huber threshold of the value loss; 0 = squared error",
                {non_negative_finite, "a finite number >= 0 (0 = the squared error)"}},
          c.huber_delta);
    visit(Field{"value_coef", "", "weight of the value loss", {positive_finite, "a finite number > 0"}}, c.value_coef);
    visit(Field{"entropy_coef", "", "weight of the entropy bonus (the squashed distribution's)",
                {non_negative_finite, "a finite number >= 0"}},
          c.entropy_coef);
    visit(Field{"actor_lr", "", "Adam learning rate of the policy and its log-std", {open_unit, "a number in (0, 1)"}},
          c.actor_lr);
    visit(Field{"critic_lr", "", "Adam learning rate of the value function", {open_unit, "a number in (0, 1)"}},
          c.critic_lr);
    visit(Field{"adam_eps", "", "Adam denominator epsilon", {positive_finite, "a finite number > 0"}}, c.adam_eps);
    visit(Field{"lr_decay", "", "both learning rates decay linearly to 0 at train.env_steps", kAnyValue}, c.lr_decay);
    visit(Field{"max_grad_norm", "", "max global gradient norm of each network per step; 0 = off",
                {non_negative_finite, "a finite number >= 0 (0 = off)"}},
          c.max_grad_norm);
    visit(Field{"value_norm", "", "learn V in running-normalised return units (MAPPO's ValueNorm)", kAnyValue},
          c.value_norm);
    visit(Field{"advantage_norm", "", "normalise the advantages over the rollout", kAnyValue}, c.advantage_norm);
    visit(Field{"actor_hidden", "", "hidden layer widths of the policy (tanh)", kAnyValue}, c.actor_hidden);
    visit(Field{"critic_hidden", "", "hidden layer widths of the value function (tanh)", kAnyValue}, c.critic_hidden);
    visit(Field{"share_parameters", "", "one policy and one value function for all agents (false: per agent)",
                kAnyValue},
          c.share_parameters);
    visit(Field{"agent_id", "", "shared networks: append the agent's one-hot id to their inputs", kAnyValue},
          c.agent_id);
    visit(Field{"log_std_init", "pre-tanh units", "the Gaussian's state-independent log-std at the start",
                {finite, "a finite number"}},
          c.log_std_init);
    visit(Field{"log_std_min", "pre-tanh units", "lower bound the log-std is clamped to", {finite, "a finite number"}},
          c.log_std_min);
    visit(Field{"log_std_max", "pre-tanh units", "upper bound the log-std is clamped to", {finite, "a finite number"}},
          c.log_std_max);
  }
};

void PpoConfig::validate() const {
  check_fields(*this, "ppo");
  validate_hidden(actor_hidden, "ppo.actor_hidden");
  validate_hidden(critic_hidden, "ppo.critic_hidden");
  require(rollout_env_steps() % minibatches == 0, "ppo.minibatches", minibatches,
          "a divisor of ppo.num_envs x ppo.rollout_steps = " + std::to_string(rollout_env_steps()) +
              " (each minibatch holds the same number of env steps)");
  require(log_std_min < log_std_max, "ppo.log_std_min", log_std_min,
          "a number below ppo.log_std_max = " + format_number(log_std_max));
  require(log_std_init >= log_std_min && log_std_init <= log_std_max, "ppo.log_std_init", log_std_init,
          "a number in [ppo.log_std_min, ppo.log_std_max] = [" + format_number(log_std_min) + ", " +
              format_number(log_std_max) + "]");
  require(!agent_id || share_parameters, "ppo.agent_id", "true",
          "false with ppo.share_parameters = false (per-agent networks know their agent)");
}

void validate_with_train(const PpoConfig& ppo, std::int64_t train_env_steps, bool on_policy) {
  if (on_policy && ppo.lr_decay && train_env_steps <= 0)
    throw std::invalid_argument("invalid ppo.lr_decay = true with train.env_steps = " + std::to_string(train_env_steps) +
                                ": the learning rates decay to 0 at train.env_steps; set a budget in env steps "
                                "(--env-steps N) or ppo.lr_decay = false");
}

std::vector<FieldRow> PpoConfig::fields() const { return field_rows(*this, "ppo"); }

void to_json(Json& j, const PpoConfig& c) { write_fields(c, j); }
void from_json(const Json& j, PpoConfig& c) { read_fields(j, c, "ppo"); }

}  // namespace spa
