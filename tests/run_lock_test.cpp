// RunLock across processes (flock is per open file, so a second process is forked to contend).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "spa/core/run_lock.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {

using spa::test::scratch_path;

// runs fn in a child process; returns its exit code
template <class Fn>
int in_child(Fn fn) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(fn());
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("run lock: a second process is refused, naming the holder; then takes it over", "[run_lock]") {
  const fs::path dir = scratch_path("spa-run-lock");
  {
    spa::RunLock lock(dir);  // creates the directory
    REQUIRE(fs::exists(dir / spa::RunLock::kFileName));
    std::ifstream in(dir / spa::RunLock::kFileName);
    long pid = 0;
    in >> pid;
    CHECK(pid == ::getpid());
    CHECK(spa::RunLock::holder(dir).find("pid " + std::to_string(::getpid())) == 0);
    const std::string want = "in use by pid " + std::to_string(::getpid()) + " on host ";
    const int code = in_child([&] {
      try {
        spa::RunLock second(dir);
        return 1;  // must not get it
      } catch (const std::invalid_argument& e) {
        return std::string(e.what()).find(want) != std::string::npos ? 0 : 2;
      }
    });
    CHECK(code == 0);
  }
  // released (as by a holder's exit, even a SIGKILL): the next process takes it over
  CHECK(spa::RunLock::holder(dir).empty());
  CHECK(in_child([&] {
          try {
            spa::RunLock again(dir);
            return 0;
          } catch (...) {
            return 1;
          }
        }) == 0);
  // a holder killed outright leaves the file, not the lock
  const pid_t child = ::fork();
  if (child == 0) {
    spa::RunLock held(dir);
    ::pause();
    ::_exit(0);
  }
  // the child writes its pid just after it takes the lock: wait for the pid, not the lock (up to
  // 30 s: a sanitizer build on a loaded 2-core machine; 600 runs of this case under ASan beside a
  // test suite and training runs all passed; issue 46)
  const std::string child_pid = "pid " + std::to_string(child);
  for (int k = 0; k < 3000 && spa::RunLock::holder(dir).find(child_pid) != 0; ++k) ::usleep(10000);
  CHECK(spa::RunLock::holder(dir).find(child_pid) == 0);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  CHECK(spa::RunLock::holder(dir).empty());
  spa::RunLock mine(dir);
  fs::remove_all(dir);
}
