// spa-cli render: one episode drawn as the paper's Fig. 4 (SVG), optionally with its full trace
// (scenario and every step) as JSON for inspection or replay elsewhere.

#include <spdlog/spdlog.h>

#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "spa/core/config_io.hpp"

namespace spa::cli {

namespace {

struct RenderCmdOptions {
  PolicySource source;
  ConfigFlags config;
  std::uint64_t seed = 0;
  std::string out = "episode.svg";
  std::string json;
  std::string title;
  bool force = false;
};

void run_render(const RenderCmdOptions& opt) {
  LoadedPolicy loaded = load_policy(opt.source, opt.config);
  const EnvEntry& entry = loaded.config.entry();
  if (!entry.render) {
    std::vector<std::string> drawn;
    for (const auto& e : env_entries())
      if (e.render) drawn.push_back(e.name);
    throw std::invalid_argument("render: env " + entry.name + " has no picture; the envs render draws: " +
                                join(drawn, ", "));
  }
  prepare_output_file(opt.out, opt.force);
  if (!opt.json.empty()) prepare_output_file(opt.json, opt.force);

  const std::string title = opt.title.empty() ? loaded.label + ", seed " + std::to_string(opt.seed) : opt.title;
  const RenderedEpisode episode = entry.render(loaded.config.sections(), *loaded.policy, opt.seed, title);
  write_file_atomic(opt.out, episode.svg);
  if (!opt.json.empty()) write_file_atomic(opt.json, episode.trace.dump(1) + "\n");
  spdlog::info("wrote {}{}: {} after {} steps", opt.out, opt.json.empty() ? "" : " and " + opt.json,
               episode.outcome, episode.length);
}

}  // namespace

void setup_render(CLI::App& app) {
  auto opt = std::make_shared<RenderCmdOptions>();
  auto* cmd = app.add_subcommand("render", "draw one episode as SVG (the paper's Fig. 4), optionally its trace as JSON");
  add_policy_flags(*cmd, opt->source);
  add_config_flags(*cmd, opt->config);
  cmd->add_option("--seed", opt->seed, "episode seed")->capture_default_str();
  cmd->add_option("--out", opt->out, "SVG file to write")->check(path_flag())->capture_default_str();
  cmd->add_option("--json", opt->json, "also write the scenario and every step as JSON")->check(path_flag());
  cmd->add_option("--title", opt->title, "figure title (default: policy and seed)");
  cmd->add_flag("--force", opt->force, "overwrite existing files");
  cmd->callback([opt]() { run_render(*opt); });
}

}  // namespace spa::cli
