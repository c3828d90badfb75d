#include "spa/learn/trained_policy.hpp"

#include <stdexcept>

#include "spa/core/config_io.hpp"
#include "spa/core/run_dir.hpp"
#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/network_backend.hpp"

namespace spa {

// the actor runs natively whatever runtime trained it: evaluation needs no LibTorch
struct ActorPolicy::Impl {
  explicit Impl(const nn::MlpShape& shape)
      : actor(network_backend(Backend::kNative).network(shape)), tape(actor->make_tape()) {}
  std::unique_ptr<nn::Network> actor;
  nn::Tensor3 input;  // [n, 1, obs_dim]
  std::unique_ptr<nn::Tape> tape;
};

ActorPolicy::ActorPolicy(ActorWeights weights, std::string name)
    : weights_(std::move(weights)), name_(std::move(name)), impl_(nullptr) {
  const auto& w = weights_;
  if (w.num_agents < 1 || w.obs_dim < 1 || w.act_dim < 1 || (w.shared && w.num_agents != 1))
    throw std::invalid_argument("ActorPolicy: agents " + std::to_string(w.num_agents) +
                                ", obs_dim " + std::to_string(w.obs_dim) + ", act_dim " +
                                std::to_string(w.act_dim) + ": expected all >= 1 (agents 1 when shared)");
  impl_ = std::make_unique<Impl>(
      nn::MlpShape{w.num_agents, w.obs_dim, {w.hidden.begin(), w.hidden.end()}, w.act_dim, true, {}});
  auto& p = impl_->actor->params();
  if (p.size() != static_cast<std::int64_t>(w.params.size()))
    throw std::invalid_argument("ActorPolicy: " + std::to_string(w.params.size()) +
                                " parameters given, the shapes need " + std::to_string(p.size()));
  std::copy(w.params.begin(), w.params.end(), p.values());
  impl_->input.resize(w.num_agents, 1, w.obs_dim);
}

ActorPolicy::~ActorPolicy() = default;

void ActorPolicy::act(const AgentArray& observations, AgentArray& actions) {
  const auto& w = weights_;
  const Eigen::Index n = w.shared ? observations.rows() : w.num_agents;
  if (observations.rows() != n || observations.cols() != w.obs_dim || n < 1)
    throw std::invalid_argument("ActorPolicy::act: observations have shape [" +
                                std::to_string(observations.rows()) + ", " +
                                std::to_string(observations.cols()) + "], expected [" +
                                (w.shared ? std::string("agents") : std::to_string(w.num_agents)) +
                                ", " + std::to_string(w.obs_dim) + "]");
  impl_->input.resize(n, 1, w.obs_dim);
  float* in = impl_->input.data.data();
  for (Eigen::Index k = 0; k < observations.size(); ++k)
    in[k] = static_cast<float>(observations.data()[k]);
  const float* o = impl_->actor->evaluate(impl_->input, *impl_->tape).data.data();
  actions.resize(n, w.act_dim);
  for (Eigen::Index k = 0; k < actions.size(); ++k) actions.data()[k] = o[k];
}

std::unique_ptr<Policy> ActorPolicy::clone() const {
  return std::make_unique<ActorPolicy>(weights_, name_);
}

std::unique_ptr<ActorPolicy> load_trained_policy(const std::filesystem::path& checkpoint_or_run_dir,
                                                 const MultiAgentEnv* env) {
  const auto path = std::filesystem::is_directory(checkpoint_or_run_dir)
                        ? RunDir(checkpoint_or_run_dir).latest_checkpoint()
                        : checkpoint_or_run_dir;
  CheckpointReader in(path);
  Json shape;
  try {
    shape = Json::parse(in.get_text("policy.json"));
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("checkpoint '" + path.string() + "' has a bad policy record: " +
                                e.what());
  }
  ActorWeights w;
  w.num_agents = shape.at("num_agents").get<int>();
  w.obs_dim = shape.at("obs_dim").get<int>();
  w.act_dim = shape.at("act_dim").get<int>();
  w.hidden = shape.at("hidden").get<std::vector<int>>();
  w.shared = shape.value("shared", false);
  w.params.resize(in.size_of("policy.actor") / sizeof(float));
  in.get("policy.actor", w.params.data(), w.params.size() * sizeof(float));
  // a shared actor acts for any number of agents: only the spaces must match
  if (env && ((!w.shared && env->num_agents() != w.num_agents) ||
              env->observation_spec().dim() != w.obs_dim ||
              env->action_spec().dim() != w.act_dim))
    throw std::invalid_argument(
        "checkpoint '" + path.string() + "' holds actors for " + std::to_string(w.num_agents) +
        " agents, obs_dim " + std::to_string(w.obs_dim) + ", act_dim " +
        std::to_string(w.act_dim) + "; the env has " + std::to_string(env->num_agents()) +
        " agents, obs_dim " + std::to_string(env->observation_spec().dim()) + ", act_dim " +
        std::to_string(env->action_spec().dim()));
  return std::make_unique<ActorPolicy>(std::move(w), shape.value("name", std::string("trained")));
}

std::vector<std::int64_t> checked_actor_widths(const ActorWeights& w, const char* who) {
  std::vector<std::int64_t> widths = {w.obs_dim};
  widths.insert(widths.end(), w.hidden.begin(), w.hidden.end());
  widths.push_back(w.act_dim);
  std::int64_t total = 0;
  for (std::size_t k = 0; k + 1 < widths.size(); ++k) total += w.num_agents * (widths[k] + 1) * widths[k + 1];
  bool positive = w.num_agents >= 1 && (!w.shared || w.num_agents == 1);
  for (auto x : widths) positive = positive && x >= 1;
  if (!positive || total != static_cast<std::int64_t>(w.params.size()))
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(w.params.size()) + " parameters for agents " +
                                std::to_string(w.num_agents) + ", obs_dim " + std::to_string(w.obs_dim) +
                                ", act_dim " + std::to_string(w.act_dim) + (w.shared ? " (shared)" : "") +
                                ": expected all sizes >= 1 (agents 1 when shared) and " + std::to_string(total) +
                                " parameters");
  return widths;
}

}  // namespace spa
