#include "spa/learn/algorithm_registry.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>

#include "spa/learn/learn_config.hpp"
#include "spa/learn/ppo_config.hpp"

namespace spa {

namespace {

// the learner section's keys that only the DDPG family reads (everything but the algo, the
// network kind and the runtime), and the train section's that only BC reads
std::vector<std::string> ddpg_only_learner_fields() {
  std::vector<std::string> out;
  for (const FieldRow& r : LearnerConfig{}.fields())
    if (r.name != "learner.algo" && r.name != "learner.network" && r.name != "learner.set_encoder" &&
        r.name != "learner.attention_heads" && r.name != "learner.backend")
      out.push_back(r.name);
  return out;
}

// functions, not globals: the registry may be built during another unit's static initialisation
std::vector<std::string> bc_train_fields() {
  return {"train.bc_episodes", "train.bc_iterations", "train.bc_eval_every", "train.bc_save_every"};
}
std::vector<std::string> matd3_fields() {
  return {"learner.target_noise_sigma", "learner.target_noise_clip", "learner.policy_delay"};
}

std::vector<std::string> joined(std::initializer_list<std::vector<std::string>> parts) {
  std::vector<std::string> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

AlgorithmEntry ddpg(const char* name, const char* summary, DdpgFlags flags) {
  AlgorithmEntry e;
  e.name = name;
  e.family = "ddpg";
  e.kind = RunKind::kOffPolicy;
  e.summary = summary;
  e.ddpg = flags;
  const bool matd3 = std::string(flags.base) == "matd3";
  e.unread = joined({{"ppo.*"}, bc_train_fields(), matd3 ? std::vector<std::string>{} : matd3_fields()});
  return e;
}

AlgorithmEntry ppo(const char* name, const char* summary, ValueInput value) {
  AlgorithmEntry e;
  e.name = name;
  e.family = "ppo";
  e.kind = RunKind::kOnPolicy;
  e.summary = summary;
  e.value_input = value;
  // no prior: MAPPO and IPPO learn from their own rollouts alone
  e.unread = joined({ddpg_only_learner_fields(), bc_train_fields(), {"train.prior"}});
  return e;
}

std::vector<AlgorithmEntry> builtin_algorithms() {
  std::vector<AlgorithmEntry> out = {
      ddpg("maddpg", "MADDPG (the paper's eqs. 1-3): per-agent centralised critics, deterministic actors",
           {"maddpg", "maddpg", "maddpg"}),
      ddpg("spa-marl", "SPA-MARL: MADDPG with the prior in the critic's target and the Q-gated cloning loss",
           {"maddpg", "spa", "dac"}),
      ddpg("spa-marl-actor", "ablation: SPA-MARL's actor loss, MADDPG's critic target", {"maddpg", "maddpg", "dac"}),
      ddpg("spa-marl-critic", "ablation: SPA-MARL's critic target, MADDPG's actor loss", {"maddpg", "spa", "maddpg"}),
      ddpg("naive-spa", "ablation: SPA-MARL with the cloning term on every sample (no gate)", {"maddpg", "spa", "naive"}),
      ddpg("matd3", "MATD3: twin critics, target-policy smoothing, delayed actor updates", {"matd3", "maddpg", "maddpg"}),
      ddpg("spa-matd3", "SPA-MARL's two changes on MATD3", {"matd3", "spa", "dac"}),
  };
  AlgorithmEntry bc;
  bc.name = "bc";
  bc.family = "bc";
  bc.kind = RunKind::kBehaviourCloning;
  bc.summary = "behaviour cloning: the actors regress the prior's actions on the prior's episodes";
  bc.ddpg = DdpgFlags{"maddpg", "spa", "dac"};  // spa-marl's, unused: what a bc config.json has always said
  {
    std::vector<std::string> unread = {"ppo.*", "train.episodes", "train.env_steps", "train.eval_every",
                                       "train.save_every"};
    for (const char* k : {"base", "critic_target", "actor_loss", "mu_reference", "critic_hidden", "set_encoder",
                          "attention_heads", "critic_lr", "gamma", "tau", "update_every", "warmup_transitions",
                          "noise_type", "noise_sigma", "noise_decay", "noise_sigma_min", "ou_theta",
                          "target_noise_sigma", "target_noise_clip", "policy_delay", "preact_penalty", "log_q_mu"})
      unread.push_back(std::string("learner.") + k);
    bc.unread = std::move(unread);
  }
  out.push_back(std::move(bc));
  out.push_back(ppo("mappo", "MAPPO (Yu et al. 2022): PPO with a centralised value over every agent's observation",
                    ValueInput::kJoint));
  out.push_back(ppo("ippo", "IPPO: PPO with each agent's value over its own observation", ValueInput::kOwn));
  // the DDPG family's flags as given
  AlgorithmEntry custom = ddpg("custom", "the DDPG family with learner.base, critic_target and actor_loss as given",
                               {"maddpg", "spa", "dac"});
  custom.ddpg.reset();
  custom.unread = joined({{"ppo.*"}, bc_train_fields()});
  out.push_back(std::move(custom));
  return out;
}

// the table: built on first use, appended to by register_algorithm (entries are never removed,
// so references into it stay valid: a deque-like reserve keeps them)
struct Registry {
  std::mutex mutex;
  std::vector<AlgorithmEntry> entries;
  Registry() : entries(builtin_algorithms()) { entries.reserve(256); }
};

Registry& registry() {
  static Registry r;
  return r;
}

std::string name_list() {
  std::string out;
  for (const auto& e : algorithms()) out += (out.empty() ? "" : " | ") + e.name;
  return out;
}

}  // namespace

const char* run_kind_name(RunKind kind) {
  switch (kind) {
    case RunKind::kOffPolicy: return "off-policy";
    case RunKind::kOnPolicy: return "on-policy";
    case RunKind::kBehaviourCloning: return "behaviour-cloning";
    case RunKind::kCustom: return "custom";
  }
  return "?";
}

const std::vector<AlgorithmEntry>& algorithms() { return registry().entries; }

bool has_algorithm(const std::string& name) {
  const auto& all = algorithms();
  return std::any_of(all.begin(), all.end(), [&](const AlgorithmEntry& e) { return e.name == name; });
}

const AlgorithmEntry& algorithm_entry(const std::string& name) {
  for (const auto& e : algorithms())
    if (e.name == name) return e;
  throw std::invalid_argument("invalid learner.algo = \"" + name + "\": expected one of " + name_list());
}

std::vector<std::string> algorithm_names() {
  std::vector<std::string> out;
  for (const auto& e : algorithms()) out.push_back(e.name);
  return out;
}

std::vector<std::string> algorithm_names(const std::string& family) {
  std::vector<std::string> out;
  for (const auto& e : algorithms())
    if (e.family == family) out.push_back(e.name);
  return out;
}

std::vector<std::string> algorithm_names(RunKind kind) {
  std::vector<std::string> out;
  for (const auto& e : algorithms())
    if (e.kind == kind) out.push_back(e.name);
  return out;
}

void register_algorithm(AlgorithmEntry entry) {
  if (entry.name.empty() || entry.family.empty())
    throw std::invalid_argument("register_algorithm: an entry needs a name and a family");
  const bool builtin_family = entry.family == "ddpg" || entry.family == "bc" || entry.family == "ppo";
  if (!builtin_family && !entry.make_run)
    throw std::invalid_argument("register_algorithm: '" + entry.name + "' of the outside family '" +
                                entry.family + "' needs a make_run");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& e : r.entries)
    if (e.name == entry.name)
      throw std::invalid_argument("register_algorithm: an algorithm called '" + entry.name + "' is registered already");
  if (r.entries.size() == r.entries.capacity())
    throw std::length_error("register_algorithm: the registry is full");
  r.entries.push_back(std::move(entry));
}

std::vector<std::string> unread_fields(const AlgorithmEntry& entry, const std::vector<std::string>& explicitly_set) {
  std::vector<std::string> out;
  for (const auto& key : explicitly_set) {
    const auto section = key.substr(0, key.find('.'));
    const bool unread = std::any_of(entry.unread.begin(), entry.unread.end(), [&](const std::string& u) {
      return u == key || u == section + ".*";
    });
    if (unread && std::find(out.begin(), out.end(), key) == out.end()) out.push_back(key);
  }
  return out;
}

}  // namespace spa
