#pragma once
// SIGINT / SIGTERM become a flag that long-running work polls, so that it can finish the current
// step, save, and exit with 130 / 143 instead of dying mid-write.

#include <atomic>
#include <stdexcept>
#include <string>

namespace spa::cli {

/// Installs the handlers (idempotent) and returns the flag they set.
const std::atomic<bool>* install_interrupt_handlers();
/// The signal that set the flag (SIGINT or SIGTERM), or 0.
int interrupt_signal();

/// Thrown after interrupted work has saved its state; main exits with 128 + signal.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& what) : std::runtime_error(what) {}
  int exit_code() const { return 128 + (interrupt_signal() ? interrupt_signal() : 2); }
};

}  // namespace spa::cli
