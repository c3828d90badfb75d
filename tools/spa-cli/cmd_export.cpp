// spa-cli export: results and actors in other tools' formats. --marl-eval DIR writes a sweep's
// runs as the raw-data JSON that InstaDeep's marl-eval (and BenchMARL) read; --run RUN writes the
// trained actors as a file Python's torch.load reads, or with --format onnx as an ONNX model
// (docs/cli.md, "export"; docs/deploy.md).

#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "spa/core/run_dir.hpp"
#include "spa/experiment/env_registry.hpp"
#ifdef SPA_HAVE_LEARN
#include "spa/learn/onnx_export.hpp"
#include "spa/learn/trained_policy.hpp"
#endif
#ifdef SPA_HAVE_TORCH
#include "spa/learn_torch/torch_backend.hpp"
#endif
#include "sweep.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

namespace {

struct ExportOptions {
  std::string marl_eval;  ///< a sweep directory
  PolicySource source;    ///< source.run_dir: a run directory
  std::string out;        ///< default DIR/marl_eval_export.json (the sweep writes DIR/marl_eval.json itself); required with --run
  std::string format = "torch";  ///< with --run: torch | onnx
  bool force = false;
  CLI::Option* checkpoint_flag = nullptr;
  CLI::Option* format_flag = nullptr;
};

void export_marl_eval(const ExportOptions& opt) {
  const fs::path dir(opt.marl_eval);
  const fs::path manifest = dir / "sweep.json";
  if (!fs::is_regular_file(manifest))
    throw std::invalid_argument("--marl-eval '" + dir.string() + "': not a sweep directory (no " +
                                manifest.string() + ")");
  const SweepManifest m = manifest_from_json(read_json_file(manifest), manifest.string());
  // not the sweep's own marl_eval.json, which every aggregation rewrites
  const fs::path out = opt.out.empty() ? dir / "marl_eval_export.json" : fs::path(opt.out);
  prepare_output_file(out, opt.force);
  const MarlEvalExport e = marl_eval_export(m, dir);
  // a file without runs would only break marl-eval later, far from the cause
  if (e.runs == 0)
    throw std::runtime_error("--marl-eval '" + dir.string() + "': no run has a usable evaluation; nothing written");
  write_file_atomic(out, e.text);
  spdlog::info("wrote {}: {} run(s){}", out.string(), e.runs,
               e.skipped.empty() ? "" : ", " + std::to_string(e.skipped.size()) + " left out");
}

void export_actor(const ExportOptions& opt) {
  if (opt.format != "torch" && opt.format != "onnx")
    throw std::invalid_argument("invalid --format = " + opt.format + ": expected torch | onnx");
  if (opt.out.empty())
    throw std::invalid_argument(std::string("--run needs --out FILE (e.g. --out ") +
                                (opt.format == "onnx" ? "actor.onnx)" : "actor.pt)"));
  const fs::path run(opt.source.run_dir);
  if (!fs::is_regular_file(RunDir(run).config()))
    throw std::invalid_argument("--run '" + run.string() + "': not a run directory (no config.json)");
  // the run's env checks the checkpoint's shapes, as evaluate does
  const ExperimentConfig config = experiment_from_file(RunDir(run).config());
#ifdef SPA_HAVE_LEARN
#ifndef SPA_HAVE_TORCH
  if (opt.format != "onnx")
    throw std::invalid_argument("--format " + opt.format + ": this " + program_name() + " was built without LibTorch "
                                "(SPA_WITH_TORCH=OFF), which writes torch.load's format; expected --format onnx");
#endif
  const auto env = make_env(config);
  const fs::path checkpoint = checkpoint_path(opt.source);
  const auto policy = load_trained_policy(checkpoint, env.get());
  prepare_output_file(opt.out, opt.force);
  const auto& w = policy->weights();
  if (opt.format == "onnx") {
    // what a reader needs to fly the actor elsewhere: what the observation holds, what the
    // action does, and the env it was trained on
    Json slices = Json::array();
    for (const auto& sl : env->observation_spec().slices)
      slices.push_back({{"name", sl.name}, {"offset", sl.offset}, {"size", sl.size}, {"members", sl.members}});
    Json sections = Json::object();
    config.sections().write(sections);
    export_actor_onnx(w,
                      {{"env_name", config.env_name()},
                       {"action_mapping", spa::action_mapping(config.entry(), config.sections())},
                       {"observation_slices", slices.dump()},
                       {"env_config", sections.dump()},
                       {"run", fs::absolute(run).lexically_normal().string()},
                       {"checkpoint", (fs::is_directory(checkpoint) ? RunDir(checkpoint).latest_checkpoint()
                                                                     : checkpoint).filename().string()}},
                      opt.out);
  } else {
#ifdef SPA_HAVE_TORCH
    export_actor_torch(w, opt.out);
#endif
  }
  std::string hidden;
  for (int h : w.hidden) hidden += (hidden.empty() ? "" : ",") + std::to_string(h);
  spdlog::info("wrote {}: {} {}, obs_dim {}, act_dim {}, hidden [{}] ({})", opt.out, w.num_agents,
               w.shared ? "shared actor" : "actors", w.obs_dim, w.act_dim, hidden,
               opt.format == "onnx" ? "ONNX" : "torch.load");
#else
  no_learner("export --run");
#endif
}

void run_export(const ExportOptions& opt) {
  const bool sweep = !opt.marl_eval.empty(), run = !opt.source.run_dir.empty();
  if (sweep == run)
    throw std::invalid_argument(std::string("export: ") + (sweep ? "--run and --marl-eval exclude each other"
                                                                 : "one of --run RUN or --marl-eval DIR is required"));
  if (sweep && opt.checkpoint_flag->count() > 0)
    throw std::invalid_argument("--checkpoint goes with --run, not --marl-eval");
  if (sweep && opt.format_flag->count() > 0)
    throw std::invalid_argument("--format goes with --run, not --marl-eval");
  if (sweep) export_marl_eval(opt);
  else export_actor(opt);
}

}  // namespace

void setup_export(CLI::App& app) {
  auto opt = std::make_shared<ExportOptions>();
  auto* cmd = app.add_subcommand("export", "write a sweep for marl-eval, or a run's actors for Python's torch.load or ONNX");
  cmd->add_option("--marl-eval", opt->marl_eval,
                  "a sweep directory: write its runs as marl-eval's raw-data JSON (default DIR/marl_eval_export.json; the sweep keeps its own DIR/marl_eval.json)")
      ->check(path_flag());
  cmd->add_option("--run", opt->source.run_dir,
                  "a training run directory: write its actors as a torch.load file (a dict with a state_dict)")
      ->check(path_flag());
  opt->checkpoint_flag = cmd->add_option("--checkpoint", opt->source.checkpoint,
                                         "with --run: 'latest' (RUN/checkpoints/latest.ckpt), a file name in RUN/checkpoints "
                                         "or a path")
                             ->capture_default_str();
  opt->format_flag = cmd->add_option("--format", opt->format,
                                     "with --run: torch (a torch.load file) or onnx (an ONNX model: input 'observations' "
                                     "[agents, obs_dim], output 'actions'; docs/deploy.md)")
                          ->capture_default_str();
  cmd->add_option("--out", opt->out, "file to write (required with --run; default DIR/marl_eval_export.json)")->check(path_flag());
  cmd->add_flag("--force", opt->force, "overwrite --out if it exists");
  cmd->callback([opt]() { run_export(*opt); });
}

}  // namespace spa::cli
