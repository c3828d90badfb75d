// A sweep run here: its plan's child processes (this very binary as `spa-cli train` and
// `spa-cli evaluate`) started a few at a time, each finished training's evaluations queued next,
// SIGINT / SIGTERM forwarded to the children, and at the end the aggregate and the failures.

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <fstream>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <fcntl.h>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "interrupt.hpp"
#include "sweep_plan.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

namespace {

// --- child processes -----------------------------------------------------------------------

/// Starts `/proc/self/exe args...` (this very binary) with stdin from /dev/null and stdout and
/// stderr appended to `log`. No shell is involved, so no argument is ever re-split or expanded.
pid_t spawn_child(const std::string& self, const std::vector<std::string>& args, const fs::path& log) {
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error("cannot open log '" + log.string() + "': " + std::strerror(errno));
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  std::string header = "=== ";
  {
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
    header += stamp;
  }
  header += " " + shell_quote(self) + join_quoted(args) + "\n";
  if (::write(log_fd, header.data(), header.size()) < 0) { /* the header is a courtesy */ }

  // argv is built before fork: after it the child may only call async-signal-safe functions
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(self.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(log_fd);
    if (null_fd >= 0) ::close(null_fd);
    throw std::runtime_error(std::string("fork failed: ") + std::strerror(err));
  }
  if (pid == 0) {
    // if the sweep dies without forwarding, the child still gets to checkpoint
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    ::execv("/proc/self/exe", argv.data());
    static const char msg[] = "spa-cli sweep: execv(/proc/self/exe) failed\n";
    if (::write(STDERR_FILENO, msg, sizeof msg - 1) < 0) { /* nothing left to report to */ }
    ::_exit(127);
  }
  ::close(log_fd);
  if (null_fd >= 0) ::close(null_fd);
  return pid;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

/// The orchestrator's log file beside its console output, for as long as the sweep runs.
class SweepLog {
 public:
  explicit SweepLog(const fs::path& file) {
    auto sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(file.string());
    sink->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
    spdlog::default_logger()->sinks().push_back(sink);
  }
  ~SweepLog() { spdlog::default_logger()->sinks().pop_back(); }
  SweepLog(const SweepLog&) = delete;
  SweepLog& operator=(const SweepLog&) = delete;
};

// --- the job loop --------------------------------------------------------------------------

/// The children running, by pid.
struct Running {
  SweepTask task;
  std::chrono::steady_clock::time_point started;
  bool signalled = false;
};

/// The job loop's progress and what it ends with.
struct Jobs {
  std::deque<SweepTask> ready;  ///< not started yet, the next first
  std::map<pid_t, Running> running;
  int done = 0, total = 0;            ///< trainings and evaluations, for the "[done/total]" of each line
  std::vector<std::string> failures;  ///< "<kind> <label> (<status>; log <file>)"
  int interrupted = 0;                ///< children stopped by a forwarded signal
};

/// Passes the signal that stopped the sweep on to every child not yet told.
void forward_interrupt(Jobs& jobs) {
  for (auto& [pid, r] : jobs.running)
    if (!r.signalled) {
      ::kill(pid, interrupt_signal() ? interrupt_signal() : SIGINT);
      r.signalled = true;
    }
}

void start_next(Jobs& jobs, const std::string& self) {
  SweepTask t = std::move(jobs.ready.front());
  jobs.ready.pop_front();
  const pid_t pid = spawn_child(self, t.args, t.log);
  spdlog::info("[{}/{} done] started {} {} (pid {}), log {}", jobs.done, jobs.total, kind_name(t.kind), t.label,
               pid, t.log.string());
  jobs.running.emplace(pid, Running{std::move(t), std::chrono::steady_clock::now()});
}

/// Counts and logs a child that exited; a training that succeeded queues its runs' evaluations.
void finish_child(Jobs& jobs, const Running& r, int status, const std::function<SweepTask(int)>& evaluation_of) {
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.started).count();
  const SweepTask& t = r.task;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    const bool training = t.kind == SweepTask::kTrain || t.kind == SweepTask::kResume;
    jobs.done += training ? static_cast<int>(t.members.size()) : 1;
    // evaluations jump the queue: finished runs then show up in partial results early
    if (training)
      for (auto it = t.members.rbegin(); it != t.members.rend(); ++it) jobs.ready.push_front(evaluation_of(*it));
    spdlog::info("[{}/{} done] finished {} {} in {:.1f} s", jobs.done, jobs.total, kind_name(t.kind), t.label, secs);
  } else if (r.signalled) {
    ++jobs.interrupted;
    spdlog::warn("[{}/{} done] interrupted {} {} ({}); log {}", jobs.done, jobs.total, kind_name(t.kind), t.label,
                 describe_status(status), t.log.string());
  } else {
    jobs.failures.push_back(std::string(kind_name(t.kind)) + " " + t.label + " (" + describe_status(status) +
                            "; log " + t.log.string() + ")");
    spdlog::error("[{}/{} done] FAILED {} {} ({}) after {:.1f} s; see {}", jobs.done, jobs.total, kind_name(t.kind),
                  t.label, describe_status(status), secs, t.log.string());
  }
}

/// Runs `jobs.ready`, at most `parallel` children at a time, until nothing is left to start and
/// every child has exited; after a signal, starts nothing more and waits for the children.
/// The last progress line ("train 1200/30000 ep ...") a child wrote to its log, or "" when none
/// yet: read from the log's tail only.
std::string last_progress_line(const fs::path& log) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  std::string last;
  std::size_t start = 0;
  for (std::size_t end = tail.find('\n'); end != std::string::npos; start = end + 1, end = tail.find('\n', start)) {
    const std::string line = tail.substr(start, end - start);
    const auto at = line.find("] train ");
    if (at != std::string::npos) last = line.substr(at + 2);
  }
  return last;
}

/// Every running training's last progress line on the console, one line each.
void log_progress(const Jobs& jobs) {
  for (const auto& [pid, r] : jobs.running) {
    (void)pid;
    if (r.task.kind != SweepTask::kTrain && r.task.kind != SweepTask::kResume) continue;
    const std::string line = last_progress_line(r.task.log);
    if (!line.empty()) spdlog::info("[{}/{} done] {}: {}", jobs.done, jobs.total, r.task.label, line);
  }
}

void run_jobs(Jobs& jobs, int parallel, const std::atomic<bool>& stop,
              const std::function<SweepTask(int)>& evaluation_of) {
  const std::string self = self_path();
  // a line per running training every 30 s (SPA_SWEEP_PROGRESS_S: another interval), so the
  // console shows more than starts and ends
  const char* every = std::getenv("SPA_SWEEP_PROGRESS_S");
  const auto kProgressEvery = std::chrono::duration<double>(every ? std::max(0.1, std::atof(every)) : 30.0);
  auto last_progress = std::chrono::steady_clock::now();
  for (;;) {
    if (stop.load()) forward_interrupt(jobs);
    if (std::chrono::steady_clock::now() - last_progress >= kProgressEvery) {
      last_progress = std::chrono::steady_clock::now();
      log_progress(jobs);
    }
    while (!stop.load() && int(jobs.running.size()) < parallel && !jobs.ready.empty()) start_next(jobs, self);
    if (jobs.running.empty()) break;

    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid == 0 || (pid < 0 && errno == EINTR)) {
      // polled rather than blocking, so that a signal arriving between the check above and
      // the wait cannot leave the children un-forwarded until one of them exits
      struct timespec nap {0, 50'000'000};
      ::nanosleep(&nap, nullptr);
      continue;
    }
    if (pid < 0) throw std::runtime_error(std::string("waitpid failed: ") + std::strerror(errno));
    const auto it = jobs.running.find(pid);
    if (it == jobs.running.end()) continue;  // not ours
    const Running r = std::move(it->second);
    jobs.running.erase(it);
    finish_child(jobs, r, status, evaluation_of);
  }
}

// --- the steps of a local sweep ------------------------------------------------------------

/// The plan as the sweep's log shows it: what runs where, then each member's note.
void log_plan(const SweepManifest& m, const fs::path& dir, const LocalSweepOptions& opt, const SweepPlan& plan) {
  if (plan.whole)
    spdlog::info("sweep {}: {} algorithm(s) x {} seed(s), packs of up to {} seed(s), {} job(s) at a time, {} "
                 "thread(s) each",
                 dir.string(), m.algos.size(), m.seeds.size(), m.pack, opt.jobs, opt.threads_per_run);
  else
    spdlog::info("sweep {}: pack {} alone, {} thread(s)", dir.string(), opt.member, opt.threads_per_run);
  for (std::size_t i = 0; i < plan.members.size(); ++i)
    if (plan.selected[i]) spdlog::info("{}: {}", plan.members[i].name, plan.notes[i]);
  if (!plan.reference && plan.whole) {
    const std::string ref = reference_policy(m);
    spdlog::info("{}: skipped: evaluated ({}/metrics.json present)", ref, ref);
  }
}

/// "<n> child process(es)<of> failed:" and one line per failure.
std::string failure_list(const std::vector<std::string>& failures, const std::string& of) {
  std::string msg = std::to_string(failures.size()) + " child process(es)" + of + " failed:";
  for (const auto& f : failures) msg += "\n  " + f;
  return msg;
}

/// The whole sweep's end: the aggregate of whatever it has, then std::runtime_error for failed
/// children or evaluations still missing.
void finish_whole_sweep(const SweepManifest& m, const fs::path& dir, const std::vector<std::string>& failures) {
  const auto missing = aggregate_sweep(m, dir);
  spdlog::info("wrote {}, {} and {}", (dir / "aggregate.csv").string(), (dir / "results.json").string(),
               (dir / "marl_eval.json").string());
  std::fputs(aggregate_table(dir).c_str(), stdout);
  if (!failures.empty())
    throw std::runtime_error(failure_list(failures, "") + "\nthe aggregate lacks " + std::to_string(missing.size()) +
                             " evaluation(s); fix the cause and run the same command again to finish");
  if (!missing.empty()) {
    std::string names;
    for (const auto& n : missing) names += (names.empty() ? "" : ", ") + n;
    throw std::runtime_error("evaluations missing after the sweep: " + names);
  }
}

}  // namespace

void run_sweep_locally(const SweepManifest& m, const fs::path& dir, const LocalSweepOptions& opt) {
  // plan first: every refusal happens before anything is written or started
  const SweepPlan plan = plan_sweep(m, dir, opt);

  // a member logs to its own output (the Slurm task's log); only the whole sweep owns sweep.log
  std::optional<SweepLog> sweep_log;
  if (plan.whole) {
    write_manifest(dir, m);
    sweep_log.emplace(dir / "logs" / "sweep.log");
  } else {
    fs::create_directories(dir / "logs");  // the children's logs
  }
  log_plan(m, dir, opt, plan);

  Jobs jobs;
  jobs.ready.assign(plan.tasks.begin(), plan.tasks.end());
  if (plan.reference) jobs.ready.push_back(*plan.reference);
  jobs.done = plan.done;
  jobs.total = plan.total;
  const std::atomic<bool>* stop = install_interrupt_handlers();
  run_jobs(jobs, opt.jobs, *stop, [&](int i) { return evaluation_task(m, dir, plan.members, i, opt.threads_per_run); });

  if (stop->load())
    throw Interrupted("sweep interrupted (" + std::to_string(jobs.interrupted) +
                      " child(ren) stopped; trainings checkpointed); run the same command again to continue");
  if (plan.whole) {
    finish_whole_sweep(m, dir, jobs.failures);
  } else if (!jobs.failures.empty()) {
    throw std::runtime_error(failure_list(jobs.failures, " of " + opt.member));
  }
}

}  // namespace spa::cli
