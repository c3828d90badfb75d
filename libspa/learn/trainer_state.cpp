#include "spa/learn/trainer_state.hpp"

#include <stdexcept>

namespace spa {

namespace {

constexpr const char* kPhaseNames[] = {"train", "collect", "fit", "done"};

Json to_json(const EpisodeTally& t) {
  return Json{{"returns", t.returns},
              {"updates", t.updates},
              {"critic_loss", t.critic_loss},
              {"actor_loss", t.actor_loss},
              {"alpha", t.alpha},
              {"clone_fraction", t.clone_fraction},
              {"actor_grad_norm", t.actor_grad_norm},
              {"q_pi", t.q_pi},
              {"q_mu", t.q_mu},
              {"thrust_count", t.thrust_count},
              {"thrust_abs", t.thrust_abs},
              {"thrust_saturated", t.thrust_saturated}};
}

EpisodeTally tally_from_json(const Json& j) {
  EpisodeTally t;
  j.at("returns").get_to(t.returns);
  j.at("updates").get_to(t.updates);
  j.at("critic_loss").get_to(t.critic_loss);
  j.at("actor_loss").get_to(t.actor_loss);
  j.at("alpha").get_to(t.alpha);
  j.at("clone_fraction").get_to(t.clone_fraction);
  j.at("actor_grad_norm").get_to(t.actor_grad_norm);
  j.at("q_pi").get_to(t.q_pi);
  j.at("q_mu").get_to(t.q_mu);
  j.at("thrust_count").get_to(t.thrust_count);
  j.at("thrust_abs").get_to(t.thrust_abs);
  j.at("thrust_saturated").get_to(t.thrust_saturated);
  return t;
}

}  // namespace

const char* phase_name(TrainPhase phase) { return kPhaseNames[static_cast<int>(phase)]; }

TrainPhase phase_from_name(const std::string& name) {
  for (int k = 0; k < 4; ++k)
    if (name == kPhaseNames[k]) return static_cast<TrainPhase>(k);
  throw std::invalid_argument("invalid phase = \"" + name +
                              "\": expected one of train, collect, fit, done");
}

Json to_json(const TrainerState& s) {
  return Json{{"phase", phase_name(s.phase)},
              {"episode", s.episode},
              {"env_steps", s.env_steps},
              {"updates", s.updates},
              {"iteration", s.iteration},
              {"in_episode", s.in_episode},
              {"episode_actions", s.episode_actions},
              {"ou_state", s.ou_state},
              {"obs", s.obs},
              {"tally", to_json(s.tally)},
              {"recent", s.recent},
              {"explore_rng", s.explore_rng.state()},
              {"sample_rng", s.sample_rng.state()},
              {"buffer_layout", s.buffer_layout},
              {"train_csv_bytes", s.train_csv_bytes},
              {"eval_csv_bytes", s.eval_csv_bytes},
              {"has_eval", s.has_eval},
              {"last_eval", s.has_eval ? to_json(s.last_eval) : Json()},
              {"last_eval_at", s.last_eval_at}};
}

TrainerState trainer_state_from_json(const Json& j, const std::vector<std::string>& metric_names) {
  TrainerState s;
  try {
    s.phase = phase_from_name(j.at("phase").get<std::string>());
    j.at("episode").get_to(s.episode);
    j.at("env_steps").get_to(s.env_steps);
    j.at("updates").get_to(s.updates);
    j.at("iteration").get_to(s.iteration);
    j.at("in_episode").get_to(s.in_episode);
    j.at("episode_actions").get_to(s.episode_actions);
    j.at("ou_state").get_to(s.ou_state);
    j.at("obs").get_to(s.obs);
    s.tally = tally_from_json(j.at("tally"));
    j.at("recent").get_to(s.recent);
    s.explore_rng.set_state(j.at("explore_rng").get<Rng::State>());
    s.sample_rng.set_state(j.at("sample_rng").get<Rng::State>());
    j.at("buffer_layout").get_to(s.buffer_layout);
    j.at("train_csv_bytes").get_to(s.train_csv_bytes);
    j.at("eval_csv_bytes").get_to(s.eval_csv_bytes);
    j.at("has_eval").get_to(s.has_eval);
    if (s.has_eval) s.last_eval = metrics_from_json(j.at("last_eval"), metric_names);
    j.at("last_eval_at").get_to(s.last_eval_at);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(e.what());
  }
  return s;
}

}  // namespace spa
