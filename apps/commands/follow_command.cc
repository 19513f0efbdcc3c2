// mavis follow SCENARIO: several ground robots circle a moving target in closed loop on one
// collaborative SLAM (CoSlamSystem over their cameras) and one orbit controller each, never on
// ground truth unless --controller-input truth asks for the bound (pipelines/follow.h). Writes
// the run folder: robot<i>_estimate/groundtruth.tum, target.csv, target_groundtruth.tum,
// orbit.csv, map.ply, timing.csv, events.txt, metrics.json, scenario.yaml and figures/
// (scripts/plot_follow.py, Python 3 with matplotlib). Prints the targets with the
// measured numbers.

#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/pipelines/progress_bar.h"
#include "mavis/pipelines/run_folder.h"
#ifdef MAVIS_PIPELINES_FOLLOW
#include "mavis/pipelines/follow.h"
#include "mavis/pipelines/follow_scenario.h"
#endif

namespace mavis::apps {

namespace {

namespace fs = std::filesystem;

constexpr const char* kDefaultScenario = "scenarios/arena_orbit.yaml";
constexpr const char* kPlotScript = "scripts/plot_follow.py";

struct FollowArgs {
  std::string scenario = kDefaultScenario;
  std::string out;
  bool overwrite = false;
  double duration_s = 0.0;
  std::uint64_t seed = 1;
  bool no_figures = false;
  bool no_progress = false;
  std::string python = "/usr/bin/python3";
  std::string controller_input;  // empty: the file's; estimate or truth
  CLI::Option* duration_option = nullptr;
  CLI::Option* seed_option = nullptr;
};

// Files shipped with mavis are found from the project root; from a build tree, in the sources.
fs::path Resolve(const std::string& relative, bool only_if_default) {
  const fs::path path = relative;
#ifdef MAVIS_SOURCE_DIR
  if ((!only_if_default || relative == kDefaultScenario) && !fs::exists(path)) {
    const fs::path in_sources = fs::path(MAVIS_SOURCE_DIR) / relative;
    if (fs::exists(in_sources)) return in_sources;
  }
#else
  (void)only_if_default;
#endif
  return path;
}

void RunFollowCommand(const FollowArgs& args) {
#ifdef MAVIS_PIPELINES_FOLLOW
  pipelines::ScenarioOverrides overrides;
  if (args.duration_option != nullptr && args.duration_option->count() > 0) {
    overrides.duration_s = args.duration_s;
  }
  if (args.seed_option != nullptr && args.seed_option->count() > 0) overrides.seed = args.seed;
  const fs::path scenario_path = Resolve(args.scenario, true);
  pipelines::FollowScenario run = pipelines::LoadFollowScenario(scenario_path, overrides);
  if (args.seed_option != nullptr && args.seed_option->count() > 0)
    run.follow.coslam.seed = args.seed;
  if (args.controller_input == "truth") {
    run.follow.controller_on_truth = true;
  } else if (args.controller_input == "estimate") {
    run.follow.controller_on_truth = false;
  } else if (!args.controller_input.empty()) {
    throw UserError(
        fmt::format("--controller-input '{}': known: estimate, truth", args.controller_input));
  }
  const fs::path out = args.out.empty() ? fs::path("runs") / run.scenario.name : fs::path(args.out);
  pipelines::PrepareRunFolder(out, args.overwrite || args.out.empty());

  pipelines::ProgressBar bar({.enabled = !args.no_progress, .label = run.scenario.name});
  const pipelines::FollowResult result = pipelines::RunFollow(
      run.scenario, run.follow,
      [&bar](Timestamp done_ns, Timestamp total_ns) { bar.Update(done_ns, total_ns); });
  bar.Finish();
  const pipelines::FollowMetrics metrics = pipelines::ComputeFollowMetrics(result);
  pipelines::WriteFollowRun(out, result, metrics, scenario_path);
  std::cout << pipelines::FormatFollowSummary(metrics);
  std::cout << fmt::format("  run folder         {}\n", out.string());
  if (!args.no_figures) {
    const pipelines::FigureRun figures =
        pipelines::RunFigureScript(args.python, Resolve(kPlotScript, false), out);
    std::cout << fmt::format("  figures            {}\n", figures.message);
  }
  std::cout << std::flush;
#else
  (void)args;
  throw UserError("mavis was built without the coslam and control modules: no `follow`");
#endif
}

}  // namespace

void RegisterFollowCommand(CLI::App& app) {
  auto args = std::make_shared<FollowArgs>();
  CLI::App* cmd = app.add_subcommand(
      "follow",
      "Ground robots circle a moving target in closed loop on collaborative SLAM (CoSLAM) and "
      "orbit controllers");
  // Not CLI11-checked: a missing file is an InputError (exit code 2) naming it.
  cmd->add_option("scenario", args->scenario, "scenario YAML file (flight: estimator: coslam)")
      ->capture_default_str();
  cmd->add_option("--out", args->out,
                  "run folder (default: runs/<scenario name>, replaced on every run)");
  cmd->add_flag("--overwrite", args->overwrite, "replace a previous run in --out");
  args->duration_option =
      cmd->add_option("--duration-s", args->duration_s, "simulated seconds (overrides the file)")
          ->check(CLI::PositiveNumber);
  args->seed_option =
      cmd->add_option("--seed", args->seed, "scenario and estimator seed (overrides the file)");
  cmd->add_flag("--no-figures", args->no_figures, "do not run the plot script");
  cmd->add_option("--python", args->python, "Python 3 with matplotlib for the figures")
      ->capture_default_str();
  cmd->add_flag("--no-progress", args->no_progress, "no progress bar on stderr");
  cmd->add_option("--controller-input", args->controller_input,
                  "what the orbit controllers see: estimate (default) or truth (the bound)");
  cmd->callback([args] { RunFollowCommand(*args); });
}

}  // namespace mavis::apps
