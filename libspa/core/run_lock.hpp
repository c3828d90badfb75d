#pragma once
// An advisory lock on a run directory, so that two processes never write one run: a requeued
// Slurm job starting while the old one still runs, or two `train --resume` by hand. flock() on
// DIR/.lock: the kernel drops it when the holder exits, however it exits (SIGKILL, a node's
// reboot for a local disk), so a lock left by a dead process is never stale, and the next
// process takes it over without a decision to make. NFS maps flock() onto its byte-range locks.

#include <filesystem>
#include <string>

namespace spa {

class RunLock {
 public:
  /// Takes the lock of `dir` (created if missing) and writes "pid host" into DIR/.lock.
  /// Throws std::invalid_argument "run directory 'DIR' is in use by pid P on host H" when
  /// another process holds it, std::runtime_error when the lock file cannot be opened.
  explicit RunLock(const std::filesystem::path& dir);
  ~RunLock();
  RunLock(RunLock&& other) noexcept;
  RunLock& operator=(RunLock&&) = delete;
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

  /// "pid P on host H" of the process holding `dir`'s lock, or "" when none does.
  static std::string holder(const std::filesystem::path& dir);

  static constexpr const char* kFileName = ".lock";

 private:
  int fd_ = -1;
};

}  // namespace spa
