// What a sweep is and what it has left to do: the manifest (sweep.json) and its comparison on a
// restart, the members and packs, the child command lines, and the planner that decides for each
// pack whether to skip, resume or (re)train it. Nothing here starts a process.

#include <algorithm>
#include <ctime>
#include <stdexcept>

#include "spa/core/run_dir.hpp"
#include "spa/core/run_paths.hpp"
#include "sweep_plan.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

// --- manifest ------------------------------------------------------------------------------

Json to_json(const SweepManifest& m) {
  Json j{{"algos", m.algos},
         {"seeds", m.seeds},
         {"episodes", m.episodes},
         {"eval_episodes", m.eval_episodes},
         {"pack", m.pack},
         {"preset", m.config.preset},
         {"config_file", m.config.config_file},
         {"env_config_file", m.config.env_config_file},
         {"overrides", m.config.overrides},
         {"init_from", m.init_from},
         {"spa_cli", m.spa_cli}};
  // only where one was chosen: a flocking sweep's manifest reads as before the registry
  if (!m.config.env.empty()) j["env"] = m.config.env;
  return j;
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
    m.config.env = j.value("env", std::string());
    m.config.config_file = j.at("config_file").get<std::string>();
    m.config.env_config_file = j.at("env_config_file").get<std::string>();
    m.config.overrides = j.at("overrides").get<std::vector<std::string>>();
    m.spa_cli = j.at("spa_cli").get<std::string>();
    // manifests written before curricula started every run fresh
    m.init_from = j.value("init_from", std::string());
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("malformed sweep manifest " + where + ": " + e.what());
  }
  return m;
}

SweepManifest read_manifest(const fs::path& file) { return manifest_from_json(read_json_file(file), file.string()); }

std::string manifest_difference(const SweepManifest& stored, const SweepManifest& now) {
  Json a = to_json(stored), b = to_json(now);
  // the binary may move or be rebuilt without changing what the sweep is
  a.erase("spa_cli");
  b.erase("spa_cli");
  const auto differences = json_differences(a, b, "there");
  return differences.empty() ? std::string() : differences.front();
}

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

// --- members and packs ---------------------------------------------------------------------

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

// --- what a run directory holds ------------------------------------------------------------

bool training_completed(const fs::path& run) {
  try {
    const Json j = read_json_file(RunDir(run).results());
    return j.value("status", "") == "completed";
  } catch (const std::exception&) {
    return false;  // absent or half-written: not finished
  }
}

std::optional<EvalMetrics> read_evaluation(const fs::path& eval_dir, int episodes) {
  try {
    if (!fs::exists(eval_dir / "metrics.json")) return std::nullopt;
    // the columns of the evaluated env (its config's env_name: flocking for older files)
    const Json doc = read_json_file(eval_dir / "metrics.json");
    const std::string env = env_name_of(doc.contains("config") ? doc.at("config") : Json::object());
    EvalMetrics m = metrics_from_json(doc.at("metrics"), env_entry(env).episode_spec().metric_names());
    if (m.episodes != episodes) return std::nullopt;
    return m;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

namespace {

fs::path run_dir(const fs::path& dir, const SweepMember& member) { return dir / "runs" / member.name; }

/// Empty when RUN/config.json is what the sweep would train now (threads aside), else the first
/// difference; throws std::invalid_argument when it cannot be read.
std::string run_config_difference(const fs::path& run, const ExperimentConfig& expected) {
  // read back through the config structs, so that a config.json of an earlier build, without
  // the fields added since, compares by the defaults it was trained with
  Json there = to_json(experiment_from_file(RunDir(run).config()));
  Json now = to_json(expected);
  // threads change speed, not results
  for (Json* j : {&there, &now})
    if (j->contains("train") && (*j)["train"].is_object()) (*j)["train"].erase("threads");
  const auto differences = json_differences(there, now, "there");
  return differences.empty() ? std::string() : differences.front();
}

/// The pack a run's pack.json names, by member name; empty without one.
std::vector<std::string> pack_of(const fs::path& run) {
  std::vector<std::string> names;
  try {
    const fs::path file = RunDir(run).pack();
    if (fs::exists(file)) names = read_json_file(file).at("runs").get<std::vector<std::string>>();
  } catch (const std::exception&) {
    names = {"(unreadable)"};
  }
  return names;
}

}  // namespace

// --- child command lines -------------------------------------------------------------------

std::string reference_policy(const SweepManifest& m) { return load_experiment(m.config).entry().priors.front(); }

std::vector<std::string> sweep_metric_names(const SweepManifest& m) {
  return load_experiment(m.config).entry().episode_spec().metric_names();
}

void append_config_flags(const ConfigFlags& c, std::vector<std::string>& args) {
  if (!c.env.empty()) args.insert(args.end(), {"--env", c.env});
  if (!c.preset.empty()) args.insert(args.end(), {"--preset", c.preset});
  if (!c.config_file.empty()) args.insert(args.end(), {"--config", c.config_file});
  if (!c.env_config_file.empty()) args.insert(args.end(), {"--env-config", c.env_config_file});
  // one --set per value: a value is never mistaken for a second key of the same flag
  for (const auto& o : c.overrides) args.insert(args.end(), {"--set", o});
}

namespace {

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
  // train puts each member's seed for {seed}: every run starts from its own seed's
  if (!m.init_from.empty())
    args.insert(args.end(), {"--init-from", (fs::path(m.init_from) / "runs" / (algo + "-s{seed}")).string()});
  const auto shared = shared_train_flags(m, threads);
  args.insert(args.end(), shared.begin(), shared.end());
  return args;
}

/// `train --resume` of a pack from one of its runs (the others follow its pack.json).
std::vector<std::string> resume_train_args(const fs::path& run, int threads) {
  return {"train", "--resume", run.string(), "--threads", std::to_string(threads)};
}

std::vector<std::string> evaluate_run_args(const SweepManifest& m, const fs::path& run, int threads) {
  // --force: an evaluation is only started when the one there is missing or stale
  return {"evaluate", "--run",   run.string(),           "--episodes", std::to_string(m.eval_episodes),
          "--threads", std::to_string(threads), "--out", (run / "eval").string(), "--force"};
}

std::vector<std::string> evaluate_reference_args(const SweepManifest& m, const fs::path& dir, int threads) {
  const std::string ref = reference_policy(m);
  std::vector<std::string> args{"evaluate", "--policy", ref, "--episodes", std::to_string(m.eval_episodes),
                                "--threads", std::to_string(threads), "--out", (dir / ref).string(),
                                "--force"};
  // the same env and APF settings as the runs were trained and evaluated with
  append_config_flags(m.config, args);
  return args;
}

}  // namespace

const char* kind_name(SweepTask::Kind k) {
  switch (k) {
    case SweepTask::kTrain: return "train";
    case SweepTask::kResume: return "resume";
    case SweepTask::kEvaluate: return "evaluate";
    case SweepTask::kReference: return "evaluate";
  }
  return "?";
}

SweepTask evaluation_task(const SweepManifest& m, const fs::path& dir, const std::vector<SweepMember>& members,
                          int i, int threads) {
  const SweepMember& member = members[i];
  return SweepTask{SweepTask::kEvaluate, {i}, member.name, evaluate_run_args(m, run_dir(dir, member), threads),
                   dir / "logs" / (member.name + ".log")};
}

// --- the planner ---------------------------------------------------------------------------

namespace {

/// What the planner finds in a member's run directory.
struct RunState {
  bool usable = false;     // config.json there and what the sweep would train now
  bool completed = false;  // results.json says completed
  bool evaluated = false;  // eval/metrics.json covers eval_episodes
};

/// The sweep's packs, or only the one labelled `member` (the others may be running elsewhere:
/// not even looked at).
std::vector<SweepPack> selected_packs(const SweepManifest& m, const std::string& member) {
  auto packs = sweep_packs(m);
  if (member.empty()) return packs;
  std::string labels;
  for (const auto& pk : packs) labels += (labels.empty() ? "" : ", ") + pk.label;
  const auto it = std::find_if(packs.begin(), packs.end(), [&](const SweepPack& pk) { return pk.label == member; });
  if (it == packs.end())
    throw std::invalid_argument("invalid --member '" + member + "': expected one of the sweep's packs: " + labels);
  return {*it};
}

/// A member's run directory as found. A config.json that differs from what the sweep would train
/// now throws std::invalid_argument, unless forced: then the run is unusable and `note` says why.
RunState inspect_run(const SweepManifest& m, const fs::path& run, const SweepMember& member, int threads,
                     bool force, std::string& note) {
  RunState st;
  st.usable = fs::exists(RunDir(run).config());
  if (st.usable) {
    std::string diff;
    try {
      diff = run_config_difference(run, member_config(m, member, threads));
    } catch (const std::invalid_argument&) {
      st.usable = false;  // an unreadable config.json: nothing to continue from
    }
    if (!diff.empty()) {
      if (!force)
        throw std::invalid_argument("run '" + run.string() + "' was trained with another configuration (" + diff +
                                    "); pass --force to retrain it");
      st.usable = false;
      note = "retraining (config changed: " + diff + ")";
    }
  }
  st.completed = st.usable && training_completed(run);
  st.evaluated = st.completed && read_evaluation(run / "eval", m.eval_episodes).has_value();
  return st;
}

/// Whether a pack's unfinished runs (`pending`) resume: every one usable and trained together as
/// (part of) this pack, or, alone, it has a checkpoint; a pack resumes whole, from any of its runs.
bool pack_resumable(const SweepPlan& plan, const std::vector<RunState>& states, const SweepPack& pk,
                    const std::vector<int>& pending, const fs::path& dir) {
  const auto& members = plan.members;
  const auto names = pack_of(run_dir(dir, members[pending.front()]));
  bool resumable = true;
  for (int i : pending) {
    const fs::path run = run_dir(dir, members[i]);
    resumable = resumable && states[i].usable && pack_of(run) == names &&
                (!names.empty() || fs::exists(RunDir(run).latest_checkpoint())) &&
                (names.empty() || std::find(names.begin(), names.end(), members[i].name) != names.end());
  }
  for (const auto& name : names) {
    bool ours = false;
    for (int i : pk.members) ours = ours || (members[i].name == name && states[i].usable);
    resumable = resumable && ours;
  }
  return resumable;
}

/// A pack's tasks: an evaluation for each run trained but not evaluated, then one training of the
/// runs not trained (resumed when it can be, else from scratch); its notes.
void schedule_pack(const SweepManifest& m, const fs::path& dir, const SweepPack& pk, int threads,
                   const std::vector<RunState>& states, SweepPlan& plan) {
  const auto& members = plan.members;
  std::vector<int> pending;
  for (int i : pk.members) {
    const RunState& st = states[i];
    if (!st.completed) {
      pending.push_back(i);
      continue;
    }
    ++plan.done;
    if (st.evaluated) {
      ++plan.done;
      plan.notes[i] = "skipped: finished (results.json and eval/metrics.json present)";
    } else {
      plan.notes[i] = "training finished; evaluating";
      plan.tasks.push_back(evaluation_task(m, dir, members, i, threads));
    }
  }
  if (pending.empty()) return;
  const fs::path log = dir / "logs" / (pk.label + ".log");
  if (pack_resumable(plan, states, pk, pending, dir)) {
    for (int i : pending)
      plan.notes[i] = "resuming from " + RunDir(run_dir(dir, members[i])).latest_checkpoint().string();
    plan.tasks.push_back(SweepTask{SweepTask::kResume, pending, pk.label,
                                   resume_train_args(run_dir(dir, members[pending.front()]), threads), log});
    return;
  }
  std::vector<std::uint64_t> seeds;
  for (int i : pending) {
    seeds.push_back(members[i].seed);
    if (plan.notes[i].empty())
      plan.notes[i] = fs::exists(run_dir(dir, members[i])) ? "restarting (nothing usable left)" : "new";
  }
  plan.tasks.push_back(
      SweepTask{SweepTask::kTrain, pending, pk.label, fresh_train_args(m, pk.algo, seeds, dir, threads), log});
}

}  // namespace

SweepPlan plan_sweep(const SweepManifest& m, const fs::path& dir, const LocalSweepOptions& opt) {
  const int threads = opt.threads_per_run;
  SweepPlan plan;
  plan.members = sweep_members(m);
  plan.whole = opt.member.empty();
  const auto packs = selected_packs(m, opt.member);

  // every selected run's directory inspected first: a refusal comes before any task is planned
  plan.selected.assign(plan.members.size(), false);
  for (const auto& pk : packs)
    for (int i : pk.members) plan.selected[i] = true;
  plan.notes.assign(plan.members.size(), "");
  std::vector<RunState> states(plan.members.size());
  for (std::size_t i = 0; i < plan.members.size(); ++i)
    if (plan.selected[i])
      states[i] = inspect_run(m, run_dir(dir, plan.members[i]), plan.members[i], threads, opt.force, plan.notes[i]);

  for (const auto& pk : packs) schedule_pack(m, dir, pk, threads, states, plan);

  // a member counts the APF evaluation as done: it is the aggregation job's
  const std::string ref = reference_policy(m);
  if (!plan.whole || read_evaluation(dir / ref, m.eval_episodes))
    ++plan.done;
  else
    plan.reference = SweepTask{SweepTask::kReference, {}, ref, evaluate_reference_args(m, dir, threads), dir / "logs" / (ref + ".log")};

  // a training and an evaluation per selected run, and the APF evaluation
  plan.total = 1;
  for (std::size_t i = 0; i < plan.members.size(); ++i) plan.total += plan.selected[i] ? 2 : 0;
  return plan;
}

}  // namespace spa::cli
