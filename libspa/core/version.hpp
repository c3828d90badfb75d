#pragma once
// The version of this build and the commit it was built from (spa-cli --version).

namespace spa {

/// "0.1.0": the CMake project's version.
const char* version();
/// The commit of the source tree at build time ("77c494d58a1b", with "-dirty" when the tree had
/// changes), "unknown" where the sources were no git checkout.
const char* build_commit();

}  // namespace spa
