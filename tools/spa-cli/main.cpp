// spa-cli: the commands of spa::cli (cli.hpp) over the built-in environments.
#include "spa/spa-cli/cli.hpp"

int main(int argc, char** argv) { return spa::cli::run(argc, argv); }
