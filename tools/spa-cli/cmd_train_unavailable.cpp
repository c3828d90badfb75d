// spa-cli train in a build without the learners (SPA_BUILD_LEARN=OFF): the subcommand exists, so
// that its help and its refusal name the reason instead of "unknown subcommand".

#include "commands.hpp"
#include "common.hpp"

namespace spa::cli {

void setup_train(CLI::App& app, int /*argc*/, char** /*argv*/) {
  auto* cmd = app.add_subcommand("train", "train a learner (not in this build: it has no LibTorch)");
  cmd->allow_extras();
  cmd->callback([]() { no_learner("train"); });
}

}  // namespace spa::cli
