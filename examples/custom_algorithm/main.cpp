// es-cli: spa-cli's commands (spa::cli::run) with the (1+1) evolution strategy registered beside
// the built-in algorithms, e.g. `es-cli train --algo es --env mpe-spread`.
#include "es.hpp"
#include "spa/spa-cli/cli.hpp"

int main(int argc, char** argv) {
  es::register_es();
  return spa::cli::run(argc, argv);
}
