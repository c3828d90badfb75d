#pragma once
// Each subcommand lives in its own file: an options struct, setup_x(CLI::App&) that declares the
// flags and registers run_x as the callback, and run_x(const XOptions&) that does the work.

#include <CLI/CLI.hpp>

namespace spa::cli {

void setup_evaluate(CLI::App& app);
void setup_config(CLI::App& app);
void setup_render(CLI::App& app);
void setup_train(CLI::App& app, int argc, char** argv);
void setup_plot(CLI::App& app);
void setup_sweep(CLI::App& app);
void setup_export(CLI::App& app);
void setup_report(CLI::App& app, int argc, char** argv);

}  // namespace spa::cli
