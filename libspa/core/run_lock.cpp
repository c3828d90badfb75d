#include "spa/core/run_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace spa {

namespace {

std::string describe(const std::filesystem::path& lock_file) {
  std::ifstream in(lock_file);
  std::string pid, host;
  in >> pid >> host;
  if (pid.empty()) return "another process (it has not written its pid yet)";
  return "pid " + pid + " on host " + (host.empty() ? "?" : host);
}

std::string host_name() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

}  // namespace

RunLock::RunLock(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const auto file = dir / kFileName;
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error("cannot open the lock file '" + file.string() + "': " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw std::invalid_argument("run directory '" + dir.string() + "' is in use by " + describe(file) +
                                  "; wait for it to end (or stop it) before running it again");
    throw std::runtime_error("cannot lock '" + file.string() + "': " + std::strerror(err));
  }
  // ours now: a previous holder, if any, has exited
  const std::string text = std::to_string(::getpid()) + " " + host_name() + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size()))
    throw std::runtime_error("cannot write the lock file '" + file.string() + "': " + std::strerror(errno));
}

RunLock::RunLock(RunLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock; the file stays, harmless
}

std::string RunLock::holder(const std::filesystem::path& dir) {
  const auto file = dir / kFileName;
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  std::string who;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) who = describe(file);
  ::close(fd);
  return who;
}

}  // namespace spa
