// spa-cli's entry point (spa::cli::run, cli.hpp). Only this file catches exceptions: usage errors
// (std::invalid_argument, bad flags) exit 2, runtime failures exit 1.

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "spa/core/version.hpp"
#include "interrupt.hpp"
#include "spa/spa-cli/cli.hpp"
#ifdef SPA_HAVE_TORCH
#include "spa/learn_torch/torch_backend.hpp"
#endif

namespace {

/// Levenshtein distance: how many single-letter edits turn a into b.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// The first word when it is no subcommand: named, with the nearest subcommand (or flag) to try,
/// instead of CLI11's "A subcommand is required".
std::string unknown_subcommand(const CLI::App& app, const std::string& word) {
  std::vector<std::string> names;
  for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
  if (std::find(names.begin(), names.end(), word) != names.end()) return "";
  std::string list, nearest;
  std::size_t best = 3;  // two edits at most make a suggestion
  for (const auto& n : names) {
    list += (list.empty() ? "" : ", ") + n;
    const std::size_t d = edit_distance(word, n);
    if (d < best) best = d, nearest = n;
  }
  for (const char* flag : {"version", "help"})
    if (word == flag) nearest = std::string("--") + flag;
  return "unknown subcommand '" + word + "'" + (nearest.empty() ? "" : "; did you mean '" + nearest + "'?") +
         " (subcommands: " + list + "; " + spa::cli::program_name() + " --help)";
}

}  // namespace

int spa::cli::run(int argc, char** argv) {
  auto console = spdlog::stderr_color_mt("spa");
  console->set_pattern("[%H:%M:%S] [%^%l%$] %v");
  spdlog::set_default_logger(console);
  spdlog::cfg::load_env_levels();
#ifdef SPA_HAVE_TORCH
  spa::register_torch_backend();  // learner.backend = torch
#endif

  const std::string& self = spa::cli::program_name();
  std::string envs;
  for (const auto& e : spa::env_entries()) envs += (envs.empty() ? "" : ", ") + e.name;
  CLI::App app{self + ": SPA-MARL on the registered envs (" + envs +
                   ") — train, evaluate, render, sweep, plot, report, export, config",
               self};
  app.require_subcommand(1);
  app.set_version_flag("--version", self + " " + spa::version() + " (commit " + spa::build_commit() + ")");
  setup_evaluate(app);
  setup_config(app);
  setup_render(app);
  setup_train(app, argc, argv);
  setup_plot(app);
  setup_sweep(app);
  setup_export(app);
  setup_report(app, argc, argv);

  if (argc >= 2 && argv[1][0] != '-') {
    const std::string message = unknown_subcommand(app, argv[1]);
    if (!message.empty()) {
      spdlog::error("{}", message);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const spa::cli::Interrupted& e) {
    spdlog::warn("{}", e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
