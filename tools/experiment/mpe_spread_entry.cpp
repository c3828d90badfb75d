// The registry entry of MPE's simple_spread (environments/mpe_spread, docs/envs.md): its section
// "env" (MpeSpreadConfig) and its priors' section "spread" (the PD law both steer with), the
// priors nearest-landmark (the sub-optimal one, as APF is for flocking) and assignment (the
// near-optimal reference), and a picture of an episode.

#include "spa/experiment/builtin_envs.hpp"
#include "spa/learn/learn_config.hpp"
#include "spa/mpe_spread/mpe_spread_env.hpp"
#include "spa/mpe_spread/mpe_spread_spec.hpp"
#include "spa/spread/spread_policies.hpp"
#include "spa/mpe_spread/mpe_spread_render.hpp"

namespace spa {

namespace {

struct MpeSpreadSections final : EnvSections {
  MpeSpreadConfig env;
  SpreadControllerConfig spread;

  std::unique_ptr<EnvSections> clone() const override { return std::make_unique<MpeSpreadSections>(*this); }
  std::vector<std::string> section_names() const override { return {"env", "spread"}; }
  void write(Json& doc) const override {
    doc["env"] = env;
    doc["spread"] = spread;
  }
  void apply(const std::string& section, const Json& patch) override {
    if (section == "env") from_json(patch, env);
    else if (section == "spread") from_json(patch, spread);
    else throw std::invalid_argument("the mpe-spread env has no section '" + section + "'");
  }
  void validate() const override {
    env.validate();
    spread.validate();
  }
  void resolve() override { env = env.resolved(); }
  void restore_n_rules() override {
    // num_landmarks' auto is num_agents: back to auto where it held that, so it follows a new N
    if (env.num_landmarks && *env.num_landmarks == env.num_agents) env.num_landmarks.reset();
  }
  void check_learner(const LearnerConfig& learner) const override {
    if (shared_networks(learner) && !(env.others_as_set && env.num_agent_neighbors > 0))
      throw std::invalid_argument(
          std::string("invalid learner.network = ") + network_kind_name(learner.network) +
          " with env.others_as_set = false or env.num_agent_neighbors = 0: the " +
          network_kind_name(learner.network) +
          " network reads each agent's k nearest others as a set; set env.num_agent_neighbors = k and "
          "env.others_as_set = true");
  }
  std::vector<FieldRow> field_rows() const override {
    std::vector<FieldRow> rows = env.fields();
    for (auto& r : spread.fields()) rows.push_back(std::move(r));
    return rows;
  }
  int num_agents() const override { return env.num_agents; }
  std::unique_ptr<MultiAgentEnv> make_env() const override { return std::make_unique<MpeSpreadEnv>(env); }
  std::unique_ptr<Policy> make_policy(const std::string& name) const override;
};

const PolicyRow<MpeSpreadSections> kPolicies[] = {
    {"nearest-landmark", "nearest-landmark (each agent to its closest landmark: the sub-optimal prior)", true,
     [](const MpeSpreadSections& c) -> std::unique_ptr<Policy> {
       return std::make_unique<NearestLandmarkPolicy>(c.env, c.spread);
     }},
    {"assignment", "assignment (a one-to-one matching of agents to landmarks: the near-optimal reference)", true,
     [](const MpeSpreadSections& c) -> std::unique_ptr<Policy> {
       return std::make_unique<AssignmentPolicy>(c.env, c.spread);
     }},
};

std::unique_ptr<Policy> MpeSpreadSections::make_policy(const std::string& name) const {
  return make_policy_from(kPolicies, *this, "mpe-spread", name);
}

}  // namespace

EnvEntry mpe_spread_env_entry() {
  EnvEntry e;
  e.name = "mpe-spread";
  e.summary = "MPE's simple_spread (cooperative navigation), continuous actions, ported from MPE2";
  e.defaults = [] { return std::make_unique<MpeSpreadSections>(); };
  // an episode is 25 steps, not the flocking env's up to 200. 30 000 episodes (750 000 env steps):
  // SPA-MARL's coverage peaks there and falls after (0.76 -> 0.33 at 60 000, seeds 0-2, the
  // return flat), measured before this default was set to it and checked on seeds 3-5
  // (docs/results.md, "A second task")
  e.default_patch = Json{{"train", {{"prior", "nearest-landmark"}, {"episodes", 30000}, {"eval_every", 1000}}}};
  add_policies(e, kPolicies);
  e.reference_label = "nearest-landmark policy";
  e.episode_spec = mpe_spread_episode_spec;
  e.action_mapping = [](const EnvSections&) {
    // MPE2's simple_env.py: u[0] += action[2] - action[1]; u[1] += action[4] - action[3]
    // (action_force in mpe_spread_env.cpp); onnx_export_test's mpe_spread case steps the env by
    // this sentence's rule
    return std::string("u in [-1, 1]^5, clipped, -> MPE2's continuous action a = (u + 1) / 2 in [0, 1]^5, "
                       "indexed from 0: a0 no-op, a1 move_left (-x), a2 move_right (+x), a3 move_down (-y), "
                       "a4 move_up (+y); the force is (a2 - a1, a4 - a3) * env.sensitivity, as in MPE2's "
                       "simple_spread_v3");
  };
  e.render = [](const EnvSections& sections, Policy& policy, std::uint64_t seed, const std::string& title) {
    MpeSpreadEnv env(dynamic_cast<const MpeSpreadSections&>(sections).env);
    const SpreadTrace trace = record_spread_episode(env, policy, seed);
    return RenderedEpisode{render_spread_svg(trace, title), to_json(trace), spread_outcome_name(trace.outcome),
                           static_cast<int>(trace.steps())};
  };
  return e;
}

}  // namespace spa
