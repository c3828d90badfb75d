// spa-cli config: print every config section with its defaults, or check a config file.

#include <spdlog/spdlog.h>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "common.hpp"

namespace spa::cli {

namespace {

struct ConfigOptions {
  bool print_defaults = false;
  ConfigFlags config;
};

void run_config(const ConfigOptions& opt) {
  if (opt.print_defaults) {
    // the env's defaults: its sections, and the generic ones with its entry's patch
    const ExperimentConfig defaults(opt.config.env.empty() ? std::string(default_env_name()) : opt.config.env);
    std::printf("%s\n", to_json(defaults).dump(2).c_str());
    return;
  }
  // without --print-defaults: resolve (and so validate) the given file and overrides
  const ExperimentConfig resolved = load_experiment(opt.config);
  std::printf("%s\n", to_json(resolved).dump(2).c_str());
}

}  // namespace

void setup_config(CLI::App& app) {
  auto opt = std::make_shared<ConfigOptions>();
  auto* cmd = app.add_subcommand(
      "config", "print the default configuration, or validate and print a resolved one");
  cmd->add_flag("--print-defaults", opt->print_defaults, "print every section's defaults as JSON (with --env NAME: that env's)");
  add_config_flags(*cmd, opt->config);
  cmd->callback([opt]() { run_config(*opt); });
}

}  // namespace spa::cli
