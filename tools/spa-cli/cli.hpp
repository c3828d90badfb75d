#pragma once
// spa-cli's commands as a library (spa::cli): a program that registers its own environments
// (spa::register_env, experiment/env_registry.hpp) and then hands its arguments here gets every
// subcommand of spa-cli, train, evaluate, render, sweep, plot, report, export and config, on
// those envs too (examples/custom_env does). spa-cli itself is this with nothing registered.

namespace spa::cli {

/// Parses argv and runs the subcommand: 0 on success, 2 on a usage error (bad flag, bad config
/// value: the message names it), 1 on a runtime failure, 130 (or 143) when interrupted. Sets up
/// spdlog's default logger ("spa", to stderr); call once per process.
int run(int argc, char** argv);

}  // namespace spa::cli
