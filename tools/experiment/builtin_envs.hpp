#pragma once
// The built-in registry entries, each defined in its own file beside the env's sections
// (flocking_entry.cpp, mpe_spread_entry.cpp); env_registry.cpp lists them.

#include "spa/experiment/env_registry.hpp"

namespace spa {

EnvEntry flocking_env_entry();
EnvEntry mpe_spread_env_entry();

}  // namespace spa
