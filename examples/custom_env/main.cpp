// rendezvous-cli: spa-cli's commands (spa::cli::run) with the rendezvous env registered beside
// the built-in ones, e.g. `rendezvous-cli train --env rendezvous --algo spa-marl`.
#include "rendezvous.hpp"
#include "spa/spa-cli/cli.hpp"

int main(int argc, char** argv) {
  rendezvous::register_rendezvous();
  return spa::cli::run(argc, argv);
}
