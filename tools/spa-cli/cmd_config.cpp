// spa-cli config: print every config section with its defaults, or check a config file.

#include <spdlog/spdlog.h>

#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "spa/core/config_fields.hpp"

namespace spa::cli {

namespace {

struct ConfigOptions {
  bool print_defaults = false;
  bool fields = false;
  ConfigFlags config;
};

void run_config(const ConfigOptions& opt) {
  if (opt.print_defaults && opt.fields)
    throw std::invalid_argument("config: --print-defaults and --fields exclude each other");
  if (opt.fields) {
    // every field of the env's sections, then eval, learner, ppo and train, with the env's defaults
    const ExperimentConfig defaults(opt.config.env.empty() ? std::string(default_env_name()) : opt.config.env);
    std::vector<FieldRow> rows = defaults.sections().field_rows();
    for (auto section : {defaults.eval.fields(), defaults.learner.fields(), defaults.ppo.fields(), defaults.train.fields()})
      for (auto& r : section) rows.push_back(std::move(r));
    std::printf("%s", field_table_markdown(rows).c_str());
    return;
  }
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
  cmd->add_flag("--fields", opt->fields,
                "print every field as a Markdown table: name, default, unit, allowed values, meaning (with --env NAME: "
                "that env's; docs/config.md)");
  add_config_flags(*cmd, opt->config);
  cmd->callback([opt]() { run_config(*opt); });
}

}  // namespace spa::cli
