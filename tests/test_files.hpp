#pragma once
// Scratch files for tests that write real directories: one name per test and process, so two
// ctest entries (or two builds) running at once never share one.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <sstream>
#include <string>

namespace spa::test {

/// TMPDIR/NAME-PID, removed with anything in it (so absent on return).
inline std::filesystem::path scratch_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

/// What f() throws as std::invalid_argument (a message the tests check), or "" when it throws
/// nothing.
inline std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// scratch_path(name), created empty.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = scratch_path(name);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The whole file, bytes as they are; empty if it cannot be read.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace spa::test
