// spa-cli: the one command-line entry point. Only this file catches exceptions: usage errors
// (std::invalid_argument, bad flags) exit 2, runtime failures exit 1.

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <stdexcept>

#include "commands.hpp"
#include "interrupt.hpp"

int main(int argc, char** argv) {
  auto console = spdlog::stderr_color_mt("spa");
  console->set_pattern("[%H:%M:%S] [%^%l%$] %v");
  spdlog::set_default_logger(console);
  spdlog::cfg::load_env_levels();

  CLI::App app{"spa-cli: SPA-MARL flocking control — train, evaluate, render, sweep, plot, export"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "spa-cli 0.1.0");
  spa::cli::setup_evaluate(app);
  spa::cli::setup_config(app);
  spa::cli::setup_render(app);
  spa::cli::setup_train(app, argc, argv);
  spa::cli::setup_plot(app);
  spa::cli::setup_sweep(app);
  spa::cli::setup_export(app);
  spa::cli::setup_report(app, argc, argv);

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
