// The registry entry that makes rendezvous an env of spa-marl: its sections, its env and its
// controller by name, and what the generic sections default to here. After register_rendezvous()
// every spa-cli command takes --env rendezvous.

#include "spa/experiment/env_registry.hpp"
#include "rendezvous.hpp"

namespace rendezvous {

namespace {

struct Sections final : spa::EnvSections {
  RendezvousConfig env;
  CentroidConfig centroid;

  std::unique_ptr<spa::EnvSections> clone() const override { return std::make_unique<Sections>(*this); }
  std::vector<std::string> section_names() const override { return {"env", "centroid"}; }
  void write(spa::Json& doc) const override {
    doc["env"] = env;
    doc["centroid"] = centroid;
  }
  void apply(const std::string& section, const spa::Json& patch) override {
    if (section == "env") from_json(patch, env);
    else if (section == "centroid") from_json(patch, centroid);
    else throw std::invalid_argument("the rendezvous env has no section '" + section + "'");
  }
  void validate() const override {
    env.validate();
    centroid.validate();
  }
  int num_agents() const override { return env.num_agents; }
  std::unique_ptr<spa::MultiAgentEnv> make_env() const override { return std::make_unique<RendezvousEnv>(env); }
  std::unique_ptr<spa::Policy> make_policy(const std::string& name) const override {
    if (name == "local-centroid") return std::make_unique<CentroidPolicy>(env, centroid);
    throw std::invalid_argument("the rendezvous env has no policy '" + name + "'");
  }
};

}  // namespace

void register_rendezvous() {
  spa::EnvEntry e;
  e.name = "rendezvous";
  e.summary = "rendezvous (examples/custom_env): every agent within a radius of the group's centroid";
  e.defaults = [] { return std::make_unique<Sections>(); };
  // episodes are at most 50 steps; the prior is this env's controller, not flocking's APF
  e.default_patch = spa::Json{{"train", {{"prior", "local-centroid"}, {"episodes", 3000}, {"eval_every", 500}}}};
  e.policies = {"local-centroid"};
  e.priors = {"local-centroid"};
  e.policy_help = {"local-centroid (to the centroid of the agents within centroid.sense_radius: the sub-optimal prior)"};
  e.reference_label = "local-centroid controller";
  e.episode_spec = episode_spec;
  spa::register_env(std::move(e));
}

}  // namespace rendezvous
