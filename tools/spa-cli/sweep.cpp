#include "sweep.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/run_dir.hpp"
#include "core/run_paths.hpp"
#include "flocking/flocking_spec.hpp"
#include "interrupt.hpp"
#include "learn/learn_config.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

// --- manifest ------------------------------------------------------------------------------

Json to_json(const SweepManifest& m) {
  return Json{{"algos", m.algos},
              {"seeds", m.seeds},
              {"episodes", m.episodes},
              {"eval_episodes", m.eval_episodes},
              {"pack", m.pack},
              {"preset", m.config.preset},
              {"config_file", m.config.config_file},
              {"env_config_file", m.config.env_config_file},
              {"overrides", m.config.overrides},
              {"spa_cli", m.spa_cli}};
}

SweepManifest manifest_from_json(const Json& j, const std::string& where) {
  SweepManifest m;
  try {
    m.algos = j.at("algos").get<std::vector<std::string>>();
    m.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
    m.episodes = j.at("episodes").get<std::int64_t>();
    m.eval_episodes = j.at("eval_episodes").get<int>();
    // manifests written before packs trained every run alone
    m.pack = j.value("pack", 1);
    m.config.preset = j.value("preset", std::string());
    m.config.config_file = j.at("config_file").get<std::string>();
    m.config.env_config_file = j.at("env_config_file").get<std::string>();
    m.config.overrides = j.at("overrides").get<std::vector<std::string>>();
    m.spa_cli = j.at("spa_cli").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("malformed sweep manifest " + where + ": " + e.what());
  }
  return m;
}

std::string manifest_difference(const SweepManifest& stored, const SweepManifest& now) {
  Json a = to_json(stored), b = to_json(now);
  // the binary may move or be rebuilt without changing what the sweep is
  a.erase("spa_cli");
  b.erase("spa_cli");
  const auto differences = json_differences(a, b, "there");
  return differences.empty() ? std::string() : differences.front();
}

std::vector<SweepMember> sweep_members(const SweepManifest& m) {
  std::vector<SweepMember> members;
  for (const auto& algo : m.algos)
    for (const auto seed : m.seeds) {
      members.push_back({algo, seed, algo + "-s" + std::to_string(seed)});
      // the run directory's name, under DIR/runs: one path component, as train --name requires
      validate_run_name(members.back().name, "the sweep's run name");
    }
  return members;
}

std::vector<SweepPack> sweep_packs(const SweepManifest& m) {
  const auto members = sweep_members(m);
  std::vector<SweepPack> packs;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const bool same = !packs.empty() && packs.back().algo == members[i].algo &&
                      static_cast<int>(packs.back().members.size()) < m.pack;
    if (!same) packs.push_back({members[i].algo, {}, ""});
    packs.back().members.push_back(static_cast<int>(i));
  }
  for (auto& p : packs) {
    p.label = p.algo + "-s";
    for (std::size_t k = 0; k < p.members.size(); ++k)
      p.label += (k ? "+" : "") + std::to_string(members[p.members[k]].seed);
  }
  return packs;
}

ExperimentConfig member_config(const SweepManifest& m, const SweepMember& member, int threads) {
  // the layering of run_train: preset first, the user's flags, then the explicit flags
  ConfigFlags flags = m.config;
  flags.overrides.insert(flags.overrides.begin(), "learner.algo=" + member.algo);
  if (m.episodes > 0) flags.overrides.push_back("train.episodes=" + std::to_string(m.episodes));
  flags.overrides.push_back("train.seed=" + std::to_string(member.seed));
  flags.overrides.push_back("train.threads=" + std::to_string(threads));
  return load_experiment(flags);
}

namespace {

void write_manifest(const fs::path& dir, const SweepManifest& m) {
  fs::create_directories(dir / "logs");
  fs::create_directories(dir / "runs");
  Json j = to_json(m);
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", std::localtime(&now));
  j["written"] = stamp;
  write_file_atomic(dir / "sweep.json", j.dump(2) + "\n");
}

// --- child command lines -------------------------------------------------------------------

void append_config_flags(const ConfigFlags& c, std::vector<std::string>& args) {
  if (!c.preset.empty()) args.insert(args.end(), {"--preset", c.preset});
  if (!c.config_file.empty()) args.insert(args.end(), {"--config", c.config_file});
  if (!c.env_config_file.empty()) args.insert(args.end(), {"--env-config", c.env_config_file});
  // one --set per value: a value is never mistaken for a second key of the same flag
  for (const auto& o : c.overrides) args.insert(args.end(), {"--set", o});
}

/// The flags of a fresh `train` that do not depend on the member.
std::vector<std::string> shared_train_flags(const SweepManifest& m, int threads) {
  std::vector<std::string> args;
  if (m.episodes > 0) args.insert(args.end(), {"--episodes", std::to_string(m.episodes)});
  args.insert(args.end(), {"--threads", std::to_string(threads)});
  append_config_flags(m.config, args);
  return args;
}

/// A fresh `train` of `seeds` of one algorithm: with --seeds, run directories <algo>-s<seed>.
std::vector<std::string> fresh_train_args(const SweepManifest& m, const std::string& algo,
                                          const std::vector<std::uint64_t>& seeds,
                                          const fs::path& dir, int threads) {
  std::string list;
  for (auto s : seeds) list += (list.empty() ? "" : ",") + std::to_string(s);
  std::vector<std::string> args{"train",      "--algo", algo, "--seeds", list,
                                "--runs-dir", (dir / "runs").string(), "--name", algo,
                                // a directory that left nothing usable is replaced
                                "--force"};
  const auto shared = shared_train_flags(m, threads);
  args.insert(args.end(), shared.begin(), shared.end());
  return args;
}

std::vector<std::string> evaluate_run_args(const SweepManifest& m, const fs::path& run, int threads) {
  // --force: an evaluation is only started when the one there is missing or stale
  return {"evaluate", "--run",   run.string(),           "--episodes", std::to_string(m.eval_episodes),
          "--threads", std::to_string(threads), "--out", (run / "eval").string(), "--force"};
}

std::vector<std::string> evaluate_apf_args(const SweepManifest& m, const fs::path& dir, int threads) {
  std::vector<std::string> args{"evaluate", "--policy", "apf", "--episodes", std::to_string(m.eval_episodes),
                                "--threads", std::to_string(threads), "--out", (dir / "apf").string(),
                                "--force"};
  // the same env and APF settings as the runs were trained and evaluated with
  append_config_flags(m.config, args);
  return args;
}

// --- what a run directory holds ------------------------------------------------------------

bool training_completed(const fs::path& run) {
  try {
    const Json j = read_json_file(RunDir(run).results());
    return j.value("status", "") == "completed";
  } catch (const std::exception&) {
    return false;  // absent or half-written: not finished
  }
}

/// The evaluation in `eval_dir` if it exists and covers `episodes` episodes.
std::optional<EvalMetrics> read_evaluation(const fs::path& eval_dir, int episodes) {
  try {
    if (!fs::exists(eval_dir / "metrics.json")) return std::nullopt;
    EvalMetrics m = metrics_from_json(read_json_file(eval_dir / "metrics.json").at("metrics"),
                                      flocking_episode_spec().metric_names());
    if (m.episodes != episodes) return std::nullopt;
    return m;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

/// Empty when RUN/config.json is what the sweep would train now (threads aside), else the first
/// difference; throws std::invalid_argument when it cannot be read.
std::string run_config_difference(const fs::path& run, const ExperimentConfig& expected) {
  // read back through the config structs, so that a config.json of an earlier build, without
  // the fields added since, compares by the defaults it was trained with
  Json there = to_json(experiment_from_json(read_json_file(RunDir(run).config())));
  Json now = to_json(expected);
  // threads change speed, not results
  for (Json* j : {&there, &now})
    if (j->contains("train") && (*j)["train"].is_object()) (*j)["train"].erase("threads");
  const auto differences = json_differences(there, now, "there");
  return differences.empty() ? std::string() : differences.front();
}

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

std::string self_path() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : p.string();
}

struct Task {
  enum Kind { kTrain, kResume, kEvaluate, kApf } kind;
  std::vector<int> members;  ///< indices into the members: a pack's (train), one (evaluate), none (apf)
  std::string label;
  std::vector<std::string> args;
  fs::path log;
};

const char* kind_name(Task::Kind k) {
  switch (k) {
    case Task::kTrain: return "train";
    case Task::kResume: return "resume";
    case Task::kEvaluate: return "evaluate";
    case Task::kApf: return "evaluate";
  }
  return "?";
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

}  // namespace

// --- the local sweep -----------------------------------------------------------------------

void run_sweep_locally(const SweepManifest& m, const fs::path& dir, const LocalSweepOptions& opt) {
  const auto members = sweep_members(m);
  const int threads = opt.threads_per_run;

  // plan first: every refusal happens before anything is written or started
  struct State {
    bool usable = false;     // config.json there and what the sweep would train now
    bool completed = false;  // results.json says completed
    bool evaluated = false;  // eval/metrics.json covers eval_episodes
    std::string note;        // why it is skipped, resumed or restarted
  };
  // --member: that pack alone (the others may be running elsewhere: not even looked at)
  auto packs = sweep_packs(m);
  if (!opt.member.empty()) {
    std::string labels;
    for (const auto& pk : packs) labels += (labels.empty() ? "" : ", ") + pk.label;
    const auto it = std::find_if(packs.begin(), packs.end(), [&](const SweepPack& pk) { return pk.label == opt.member; });
    if (it == packs.end())
      throw std::invalid_argument("invalid --member '" + opt.member + "': expected one of the sweep's packs: " + labels);
    packs = {*it};
  }
  std::vector<bool> selected(members.size(), false);
  for (const auto& pk : packs)
    for (int i : pk.members) selected[i] = true;
  std::vector<State> states(members.size());
  for (std::size_t i = 0; i < members.size(); ++i) {
    if (!selected[i]) continue;
    const fs::path run = dir / "runs" / members[i].name;
    State& st = states[i];
    st.usable = fs::exists(RunDir(run).config());
    if (st.usable) {
      std::string diff;
      try {
        diff = run_config_difference(run, member_config(m, members[i], threads));
      } catch (const std::invalid_argument&) {
        st.usable = false;  // an unreadable config.json: nothing to continue from
      }
      if (!diff.empty()) {
        if (!opt.force)
          throw std::invalid_argument("run '" + run.string() + "' was trained with another configuration (" +
                                      diff + "); pass --force to retrain it");
        st.usable = false;
        st.note = "retraining (config changed: " + diff + ")";
      }
    }
    st.completed = st.usable && training_completed(run);
    st.evaluated = st.completed && read_evaluation(run / "eval", m.eval_episodes).has_value();
  }
  auto evaluate_task = [&](int i) {
    const fs::path run = dir / "runs" / members[i].name;
    return Task{Task::kEvaluate, {i}, members[i].name, evaluate_run_args(m, run, threads),
                dir / "logs" / (members[i].name + ".log")};
  };
  // the pack a member's pack.json names, by member name; empty without one
  auto pack_of = [&](int i) {
    std::vector<std::string> names;
    try {
      const fs::path file = RunDir(dir / "runs" / members[i].name).pack();
      if (fs::exists(file)) names = read_json_file(file).at("runs").get<std::vector<std::string>>();
    } catch (const std::exception&) {
      names = {"(unreadable)"};
    }
    return names;
  };

  int finished_units = 0;  // trainings and evaluations found done
  std::vector<Task> first;
  for (const auto& pk : packs) {
    std::vector<int> pending;
    for (int i : pk.members) {
      State& st = states[i];
      if (!st.completed) {
        pending.push_back(i);
        continue;
      }
      ++finished_units;
      if (st.evaluated) {
        ++finished_units;
        st.note = "skipped: finished (results.json and eval/metrics.json present)";
      } else {
        st.note = "training finished; evaluating";
        first.push_back(evaluate_task(i));
      }
    }
    if (pending.empty()) continue;
    // resumable: every unfinished run is usable and they were trained together as (part of) this
    // pack, or, alone, it has a checkpoint; a pack resumes whole, from any of its runs
    const auto names = pack_of(pending.front());
    bool resumable = true;
    for (int i : pending) {
      const fs::path run = dir / "runs" / members[i].name;
      resumable = resumable && states[i].usable && pack_of(i) == names &&
                  (!names.empty() || fs::exists(RunDir(run).latest_checkpoint())) &&
                  (names.empty() || std::find(names.begin(), names.end(), members[i].name) != names.end());
    }
    for (const auto& name : names) {
      bool ours = false;
      for (int i : pk.members) ours = ours || (members[i].name == name && states[i].usable);
      resumable = resumable && ours;
    }
    const fs::path log = dir / "logs" / (pk.label + ".log");
    if (resumable) {
      const fs::path run = dir / "runs" / members[pending.front()].name;
      for (int i : pending) states[i].note = "resuming from " + RunDir(dir / "runs" / members[i].name).latest_checkpoint().string();
      first.push_back(Task{Task::kResume, pending, pk.label,
                           {"train", "--resume", run.string(), "--threads", std::to_string(threads)}, log});
    } else {
      std::vector<std::uint64_t> seeds;
      for (int i : pending) {
        seeds.push_back(members[i].seed);
        if (states[i].note.empty())
          states[i].note = fs::exists(dir / "runs" / members[i].name) ? "restarting (nothing usable left)" : "new";
      }
      first.push_back(Task{Task::kTrain, pending, pk.label, fresh_train_args(m, pk.algo, seeds, dir, threads), log});
    }
  }
  const bool whole = opt.member.empty();
  std::optional<Task> apf;
  if (!whole || read_evaluation(dir / "apf", m.eval_episodes))
    ++finished_units;
  else
    apf = Task{Task::kApf, {}, "apf", evaluate_apf_args(m, dir, threads), dir / "logs" / "apf.log"};

  // a member logs to its own output (the Slurm task's log); only the whole sweep owns sweep.log
  std::optional<SweepLog> sweep_log;
  if (whole) {
    write_manifest(dir, m);
    sweep_log.emplace(dir / "logs" / "sweep.log");
  } else {
    fs::create_directories(dir / "logs");  // the children's logs
  }

  const std::string self = self_path();
  // a training and an evaluation per selected run, and the APF evaluation (a member counts it
  // as done: it is the aggregation job's)
  int total = 1;
  for (std::size_t i = 0; i < members.size(); ++i) total += selected[i] ? 2 : 0;
  int done = finished_units;
  if (whole)
    spdlog::info("sweep {}: {} algorithm(s) x {} seed(s), packs of up to {} seed(s), {} job(s) at a time, {} "
                 "thread(s) each",
                 dir.string(), m.algos.size(), m.seeds.size(), m.pack, opt.jobs, threads);
  else
    spdlog::info("sweep {}: pack {} alone, {} thread(s)", dir.string(), opt.member, threads);
  std::deque<Task> ready(first.begin(), first.end());
  for (std::size_t i = 0; i < members.size(); ++i)
    if (selected[i]) spdlog::info("{}: {}", members[i].name, states[i].note);
  if (apf) ready.push_back(*apf);
  else if (whole) spdlog::info("apf: skipped: evaluated (apf/metrics.json present)");

  const std::atomic<bool>* stop = install_interrupt_handlers();
  struct Running {
    Task task;
    std::chrono::steady_clock::time_point started;
    bool signalled = false;
  };
  std::map<pid_t, Running> running;
  std::vector<std::string> failures;
  int interrupted = 0;
  for (;;) {
    if (stop->load()) {
      for (auto& [pid, r] : running)
        if (!r.signalled) {
          ::kill(pid, interrupt_signal() ? interrupt_signal() : SIGINT);
          r.signalled = true;
        }
    }
    while (!stop->load() && int(running.size()) < opt.jobs && !ready.empty()) {
      Task t = std::move(ready.front());
      ready.pop_front();
      const pid_t pid = spawn_child(self, t.args, t.log);
      spdlog::info("[{}/{} done] started {} {} (pid {}), log {}", done, total, kind_name(t.kind), t.label, pid,
                   t.log.string());
      running.emplace(pid, Running{std::move(t), std::chrono::steady_clock::now()});
    }
    if (running.empty()) break;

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
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not ours
    Running r = std::move(it->second);
    running.erase(it);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.started).count();
    const Task& t = r.task;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      const bool training = t.kind == Task::kTrain || t.kind == Task::kResume;
      done += training ? static_cast<int>(t.members.size()) : 1;
      // evaluations jump the queue: finished runs then show up in partial results early
      if (training)
        for (auto it = t.members.rbegin(); it != t.members.rend(); ++it) ready.push_front(evaluate_task(*it));
      spdlog::info("[{}/{} done] finished {} {} in {:.1f} s", done, total, kind_name(t.kind), t.label, secs);
    } else if (r.signalled) {
      ++interrupted;
      spdlog::warn("[{}/{} done] interrupted {} {} ({}); log {}", done, total, kind_name(t.kind), t.label,
                   describe_status(status), t.log.string());
    } else {
      failures.push_back(std::string(kind_name(t.kind)) + " " + t.label + " (" + describe_status(status) +
                         "; log " + t.log.string() + ")");
      spdlog::error("[{}/{} done] FAILED {} {} ({}) after {:.1f} s; see {}", done, total, kind_name(t.kind),
                    t.label, describe_status(status), secs, t.log.string());
    }
  }

  if (stop->load())
    throw Interrupted("sweep interrupted (" + std::to_string(interrupted) +
                      " child(ren) stopped; trainings checkpointed); run the same command again to continue");

  if (!whole) {
    if (!failures.empty()) {
      std::string msg = std::to_string(failures.size()) + " child process(es) of " + opt.member + " failed:";
      for (const auto& f : failures) msg += "\n  " + f;
      throw std::runtime_error(msg);
    }
    return;
  }
  const auto missing = aggregate_sweep(m, dir);
  spdlog::info("wrote {}, {} and {}", (dir / "aggregate.csv").string(), (dir / "results.json").string(),
               (dir / "marl_eval.json").string());
  if (!failures.empty()) {
    std::string msg = std::to_string(failures.size()) + " child process(es) failed:";
    for (const auto& f : failures) msg += "\n  " + f;
    msg += "\nthe aggregate lacks " + std::to_string(missing.size()) +
           " evaluation(s); fix the cause and run the same command again to finish";
    throw std::runtime_error(msg);
  }
  if (!missing.empty()) {
    std::string names;
    for (const auto& n : missing) names += (names.empty() ? "" : ", ") + n;
    throw std::runtime_error("evaluations missing after the sweep: " + names);
  }
}

// --- aggregation ---------------------------------------------------------------------------

namespace {

/// RUN/metrics/eval.csv column by column, keyed by header name (the episode column as
/// "episodes", whichever spelling the header uses); null when there is no such file.
Json read_eval_curve(const fs::path& csv) {
  if (!fs::is_regular_file(csv)) return nullptr;
  CsvTable table;
  try {
    table = read_csv_table(csv);
  } catch (const std::invalid_argument&) {
    return nullptr;
  }
  if (table.header.empty()) return nullptr;
  std::vector<std::string> header = table.header;
  for (auto& h : header)
    if (h == "episode") h = "episodes";
  std::vector<Json> columns(header.size(), Json::array());
  for (const auto& row : table.rows)
    for (std::size_t c = 0; c < header.size(); ++c) {
      char* end = nullptr;
      const std::string f = c < row.fields.size() ? row.fields[c] : "";
      const double v = std::strtod(f.c_str(), &end);
      if (f.empty() || *end != '\0' || !std::isfinite(v)) columns[c].push_back(nullptr);
      else columns[c].push_back(v);
    }
  Json curve = Json::object();
  for (std::size_t c = 0; c < header.size(); ++c) curve[header[c]] = std::move(columns[c]);
  return curve;
}

/// What the aggregate and the marl-eval export read of one run: its final evaluation (when its
/// training completed and the evaluation covers the sweep's episodes) and its eval.csv curve.
struct RunResults {
  SweepMember member;
  fs::path dir;
  std::optional<EvalMetrics> eval;
  Json curve;  ///< read_eval_curve; null without eval.csv
};

/// Every member's results, each run's files read once.
std::vector<RunResults> read_run_results(const SweepManifest& m, const fs::path& dir) {
  std::vector<RunResults> out;
  for (const auto& mb : sweep_members(m)) {
    RunResults r{mb, dir / "runs" / mb.name, std::nullopt, nullptr};
    r.eval = training_completed(r.dir) ? read_evaluation(r.dir / "eval", m.eval_episodes) : std::nullopt;
    if (r.eval) r.curve = read_eval_curve(RunDir(r.dir).eval_csv());
    out.push_back(std::move(r));
  }
  return out;
}

MarlEvalExport marl_eval_from(const SweepManifest& m, const fs::path& dir, const std::vector<RunResults>& results);

}  // namespace

std::vector<std::string> aggregate_sweep(const SweepManifest& m, const fs::path& dir) {
  const auto results_of_runs = read_run_results(m, dir);
  std::vector<std::string> missing;
  Json algorithms = Json::object(), runs = Json::object();

  // every run trains the flocking env: its metrics are the table's columns
  const std::vector<std::string> metric_names = flocking_episode_spec().metric_names();
  std::string csv = "algo,runs,se_over";
  for (const auto& name : metric_names) csv += "," + name + "," + name + "_se";
  csv += "\n";
  auto csv_row = [&](const std::string& algo, std::size_t n, const char* over, const EvalMetrics* e) {
    csv += algo + "," + std::to_string(n) + "," + over;
    for (const auto& name : metric_names)
      csv += e ? "," + format_exact(e->at(name).mean) + "," + format_exact(e->at(name).stderr_) : ",,";
    csv += "\n";
  };

  for (const auto& algo : m.algos) {
    std::vector<EvalMetrics> per_seed;
    Json names = Json::array(), seeds = Json::array(), absent = Json::array();
    for (const auto& r : results_of_runs) {
      const SweepMember& mb = r.member;
      if (mb.algo != algo) continue;
      if (!r.eval) {
        missing.push_back(mb.name);
        absent.push_back(mb.name);
        continue;
      }
      per_seed.push_back(*r.eval);
      names.push_back(mb.name);
      seeds.push_back(mb.seed);
      runs[mb.name] = {{"algo", mb.algo},
                       {"seed", mb.seed},
                       {"dir", (fs::path("runs") / mb.name).string()},
                       {"metrics", to_json(*r.eval)},
                       {"curve", r.curve}};
    }
    const EvalMetrics pooled = pool_over_seeds(per_seed);
    algorithms[algo] = {{"runs", names},
                        {"seeds", seeds},
                        {"missing", absent},
                        {"stderr_over", "seeds"},
                        {"metrics", per_seed.empty() ? Json() : to_json(pooled)}};
    csv_row(algo, per_seed.size(), "seeds", per_seed.empty() ? nullptr : &pooled);
  }

  // one deterministic controller, one evaluation: its spread is over episodes, not seeds
  const auto apf = read_evaluation(dir / "apf", m.eval_episodes);
  if (!apf) missing.push_back("apf");
  algorithms["apf"] = {{"runs", Json::array()},
                       {"seeds", Json::array()},
                       {"missing", apf ? Json::array() : Json::array({"apf"})},
                       {"dir", "apf"},
                       {"stderr_over", "episodes"},
                       {"metrics", apf ? to_json(*apf) : Json()}};
  csv_row("apf", apf ? 1 : 0, "episodes", apf ? &*apf : nullptr);

  Json order = m.algos;
  order.push_back("apf");
  const Json results{{"manifest", to_json(m)},   {"eval_episodes", m.eval_episodes}, {"algos", order},
                     {"algorithms", algorithms}, {"runs", runs},                     {"missing", missing}};
  write_file_atomic(dir / "aggregate.csv", csv);
  write_file_atomic(dir / "results.json", results.dump(2) + "\n");
  write_file_atomic(dir / "marl_eval.json", marl_eval_from(m, dir, results_of_runs).text);
  return missing;
}

namespace {

/// "n<agents>-m<obstacles>" of the env the sweep's runs were trained on: the first run's
/// config.json, else the config the sweep would train now.
std::string marl_eval_task(const SweepManifest& m, const fs::path& dir, const std::vector<SweepMember>& members) {
  for (const auto& mb : members) {
    try {
      const Json env = read_json_file(RunDir(dir / "runs" / mb.name).config()).at("env");
      return "n" + std::to_string(env.at("num_agents").get<int>()) + "-m" +
             std::to_string(env.at("num_obstacles").get<int>());
    } catch (const std::exception&) {
      // no such run yet: try the next
    }
  }
  // no run trained yet, so no run to export either: the name only has to be a name
  try {
    const auto env = member_config(m, members.front(), 1).env;
    return "n" + std::to_string(env.num_agents) + "-m" + std::to_string(env.num_obstacles);
  } catch (const std::invalid_argument& e) {
    spdlog::warn("marl-eval export: task named 'unknown': no run has a config.json and {}", e.what());
    return "unknown";
  }
}

/// marl-eval's name for each of our metrics; its convention calls the episode return "return".
std::string marl_eval_metric(const std::string& name) { return name == "reward" ? "return" : name; }

}  // namespace

MarlEvalExport marl_eval_export(const SweepManifest& m, const fs::path& dir) {
  return marl_eval_from(m, dir, read_run_results(m, dir));
}

namespace {

MarlEvalExport marl_eval_from(const SweepManifest& m, const fs::path& dir, const std::vector<RunResults>& results) {
  using Ordered = nlohmann::ordered_json;  // marl-eval reads steps and runs in file order
  const auto members = sweep_members(m);
  MarlEvalExport result;
  Ordered algorithms = Ordered::object();
  for (const auto& algo : m.algos) {
    Ordered runs = Ordered::object();
    for (const auto& r : results) {
      const SweepMember& mb = r.member;
      if (mb.algo != algo) continue;
      const fs::path& run = r.dir;
      if (!r.eval) {
        spdlog::warn("marl-eval export: leaving out {}: no usable evaluation in {}", mb.name, run.string());
        result.skipped.push_back(mb.name);
        continue;
      }
      const EvalMetrics* eval = &*r.eval;
      Ordered steps = Ordered::object();
      const Json& curve = r.curve;
      // behaviour cloning evaluates during its fit, after all its env steps: its x axis is the
      // fit's iteration
      LearnerConfig learner;
      learner.algo = algo;
      const std::string x = is_behaviour_cloning(learner) ? "iteration" : "env_steps";
      if (curve.is_null() || !curve.contains(x)) {
        spdlog::warn("marl-eval export: {} has no periodic evaluations ({}); only its absolute_metrics",
                     mb.name, RunDir(run).eval_csv().string());
      } else {
        const Json& counts = curve.at(x);
        for (std::size_t j = 0; j < counts.size(); ++j) {
          Ordered step = Ordered::object();
          step["step_count"] = counts[j].is_number() ? static_cast<std::int64_t>(counts[j].get<double>()) : 0;
          for (const auto& name : eval->names) {
            // a value eval.csv does not hold as a number stays null rather than vanishing
            const Json& v = curve.contains(name) ? curve.at(name)[j] : Json();
            step[marl_eval_metric(name)] = Ordered::array({v.is_number() ? Ordered(v.get<double>()) : Ordered()});
          }
          steps["step_" + std::to_string(j)] = std::move(step);
        }
      }
      Ordered absolute = Ordered::object();
      for (std::size_t k = 0; k < eval->names.size(); ++k)
        absolute[marl_eval_metric(eval->names[k])] = Ordered::array({eval->values[k].mean});
      steps["absolute_metrics"] = std::move(absolute);
      runs["run_" + std::to_string(runs.size())] = std::move(steps);
      ++result.runs;
    }
    // marl-eval indexes every algorithm by the first one's runs: an empty one would break it
    if (runs.empty()) spdlog::warn("marl-eval export: leaving out {}: none of its runs is usable", algo);
    else algorithms[algo] = std::move(runs);
  }
  Ordered task = Ordered::object();
  task[marl_eval_task(m, dir, members)] = std::move(algorithms);
  Ordered doc = Ordered::object();
  doc["spa-flocking"] = std::move(task);
  result.text = doc.dump(2) + "\n";
  return result;
}

}  // namespace

// --- Slurm ---------------------------------------------------------------------------------

namespace {

void write_script(const fs::path& path, const std::string& text) {
  write_file_atomic(path, text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
}

}  // namespace

std::string write_slurm_scripts(const SweepManifest& m, const fs::path& dir_in, int max_parallel,
                                int threads_per_run, bool force) {
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  const auto members = sweep_members(m);
  const std::string cli = shell_quote(m.spa_cli), sweep = shell_quote(dir.string());
  const std::string threads = std::to_string(threads_per_run);
  // #SBATCH lines are not shell words: a quoted path there would not survive sbatch's parsing
  if (dir.string().find_first_of(" \t\n") != std::string::npos)
    throw std::invalid_argument("--emit slurm: --out '" + dir.string() + "' contains whitespace, which #SBATCH "
                                "--output cannot hold; choose another directory");
  write_manifest(dir, m);

  const auto packs = sweep_packs(m);
  std::string list;
  for (const auto& pk : packs) {
    std::string seeds;
    for (int i : pk.members) seeds += (seeds.empty() ? "" : ",") + std::to_string(members[i].seed);
    list += pk.label + " " + pk.algo + " " + seeds + "\n";
  }
  write_file_atomic(dir / "runs.txt", list);

  std::string array = "0-" + std::to_string(packs.size() - 1);
  if (max_parallel > 0) array += "%" + std::to_string(max_parallel);
  std::string s;
  s += "#!/bin/bash\n";
  s += "# Written by `spa-cli sweep --emit slurm`. One array task per line of runs.txt (label algo seeds): it\n";
  s += "# trains that pack of seeds in one process (resumes it, or skips the runs already finished) and\n";
  s += "# evaluates each of its runs.\n";
  s += "#SBATCH --job-name=spa-sweep\n";
  s += "#SBATCH --requeue\n";
  s += "#SBATCH --open-mode=append\n";
  s += "#SBATCH --array=" + array + "\n";
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=" + threads + "\n";
  s += "#SBATCH --output=" + (dir / "logs" / "slurm-%A_%a.out").string() + "\n";
  s += "set -euo pipefail\n";
  s += "spa_cli=" + cli + "\n";
  s += "sweep=" + sweep + "\n";
  s += "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"$sweep/runs.txt\")\n";
  s += "read -r label _ <<<\"$line\" || true\n";
  s += "if [ -z \"${label:-}\" ]; then echo \"no line $SLURM_ARRAY_TASK_ID in $sweep/runs.txt\" >&2; exit 2; fi\n";
  s += "exec >>\"$sweep/logs/$label.log\" 2>&1\n";
  s += "echo \"=== $(date '+%F %T') slurm task ${SLURM_ARRAY_JOB_ID:-?}_${SLURM_ARRAY_TASK_ID} on $(hostname): $label"
       " (restart ${SLURM_RESTART_COUNT:-0})\"\n";
  s += "# skip what is finished, resume what is checkpointed, train the rest: the local sweep's rule, in\n";
  s += "# spa-cli. Slurm's SIGTERM (preemption, scontrol requeue) checkpoints the training; the requeued\n";
  s += "# task resumes it.\n";
  s += "exec \"$spa_cli\" sweep --out \"$sweep\" --member \"$label\" --threads-per-run " + threads +
       (force ? " --force" : "") + "\n";
  write_script(dir / "sweep.sbatch", s);

  std::vector<std::string> apf_flags;
  append_config_flags(m.config, apf_flags);
  std::string a;
  a += "#!/bin/bash\n";
  a += "# Written by `spa-cli sweep --emit slurm`; runs after every task of sweep.sbatch succeeded:\n";
  a += "# evaluates the APF controller once, then pools the runs' evaluations into aggregate.csv.\n";
  a += "#SBATCH --job-name=spa-sweep-aggregate\n";
  a += "#SBATCH --ntasks=1\n";
  a += "#SBATCH --cpus-per-task=" + threads + "\n";
  a += "#SBATCH --output=" + (dir / "logs" / "aggregate-%j.out").string() + "\n";
  a += "set -euo pipefail\n";
  a += "spa_cli=" + cli + "\n";
  a += "sweep=" + sweep + "\n";
  a += "if [ ! -f \"$sweep/apf/metrics.json\" ]; then\n";
  a += "  \"$spa_cli\" evaluate --policy apf --episodes " + std::to_string(m.eval_episodes) + " --threads " + threads +
       " --out \"$sweep/apf\" --force" + join_quoted(apf_flags) + " >>\"$sweep/logs/apf.log\" 2>&1\n";
  a += "fi\n";
  a += "\"$spa_cli\" sweep --out \"$sweep\" --aggregate-only\n";
  write_script(dir / "aggregate.sbatch", a);

  std::string sub;
  sub += "#!/bin/bash\n";
  sub += "# Submits the sweep's job array, and the aggregation to run once all of it succeeded.\n";
  sub += "# Extra arguments go to both sbatch calls (e.g. --partition=P --time=HH:MM:SS).\n";
  sub += "set -euo pipefail\n";
  sub += "cd " + sweep + "\n";
  sub += "jid=$(sbatch --parsable \"$@\" " + shell_quote((dir / "sweep.sbatch").string()) + ") && \\\n";
  sub += "  ajid=$(sbatch --parsable \"$@\" --dependency=afterok:\"${jid%%;*}\" " +
         shell_quote((dir / "aggregate.sbatch").string()) + ")\n";
  sub += "echo \"submitted job array ${jid%%;*} (" + std::to_string(packs.size()) + " tasks, " +
         std::to_string(members.size()) + " runs) and aggregation ${ajid%%;*}\"\n";
  write_script(dir / "submit.sh", sub);
  return "bash " + shell_quote((dir / "submit.sh").string());
}

}  // namespace spa::cli
