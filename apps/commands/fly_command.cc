// mavis fly [SCENARIO]: flies the scenario's quadrotor in closed loop on its own estimate, never
// on ground truth, and writes the run folder. The scenario's flight section picks the loop:
//  - `estimator: slam` (scenarios/ardrone_*.yaml): the toy drone of thesis ch. 4 on its forward
//    monocular SLAM, the drone EKF and the PID path follower (pipelines/drone_flight.h); run
//    folder: reference/estimate/groundtruth.tum, scale.csv, flight.csv, frames.csv, timing.csv,
//    metrics.json, scenario.yaml, figures/ (scripts/plot_drone_flight.py);
//  - otherwise (scenarios/ultralight_*.yaml): the 50 g quadrotor of ch. 3 on its downward
//    optical-flow VO (pipelines/vo_flight.h; scripts/plot_flight.py).
// Figures need Python 3 with matplotlib. Prints the chapter's targets with the measured numbers.
// --duration-s and --seed act as if the file said so (pipelines::LoadScenarioWithOverrides).

#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/pipelines/flight_metrics.h"
#include "mavis/pipelines/progress_bar.h"
#include "mavis/pipelines/run_folder.h"
#include "mavis/pipelines/vo_flight.h"
#include "mavis/pipelines/vo_flight_scenario.h"
#ifdef MAVIS_PIPELINES_DRONE_FLIGHT
#include "mavis/pipelines/drone_flight.h"
#include "mavis/pipelines/drone_flight_metrics.h"
#include "mavis/pipelines/drone_flight_scenario.h"
#endif

namespace mavis::apps {

namespace {

namespace fs = std::filesystem;

constexpr const char* kDefaultScenario = "scenarios/ultralight_hover.yaml";
constexpr const char* kPlotScript = "scripts/plot_flight.py";
constexpr const char* kDronePlotScript = "scripts/plot_drone_flight.py";

struct FlyArgs {
  std::string scenario = kDefaultScenario;
  std::string out;
  bool overwrite = false;
  double duration_s = 0.0;
  std::uint64_t seed = 1;
  bool no_figures = false;
  bool no_progress = false;
  std::string python = "/usr/bin/python3";
  std::string controller_input;  // empty: the file's; estimate or truth
  std::string plan;              // empty: the file's; A, B or C
  CLI::Option* duration_option = nullptr;
  CLI::Option* seed_option = nullptr;
};

// Files shipped with mavis are found from the project root; from a build tree, in the sources.
fs::path Resolve(const std::string& relative, bool only_if_default, const char* default_value) {
  const fs::path path = relative;
#ifdef MAVIS_SOURCE_DIR
  if ((!only_if_default || relative == default_value) && !fs::exists(path)) {
    const fs::path in_sources = fs::path(MAVIS_SOURCE_DIR) / relative;
    if (fs::exists(in_sources)) return in_sources;
  }
#else
  (void)only_if_default;
  (void)default_value;
#endif
  return path;
}

#ifdef MAVIS_PIPELINES_DRONE_FLIGHT
void RunDroneFly(const FlyArgs& args, const fs::path& scenario_path,
                 const pipelines::ScenarioOverrides& overrides) {
  pipelines::DroneFlightScenario flight =
      pipelines::LoadDroneFlightScenario(scenario_path, overrides);
  if (args.controller_input == "truth") {
    flight.flight.controller_on_truth = true;
  } else if (args.controller_input == "estimate") {
    flight.flight.controller_on_truth = false;
  } else if (!args.controller_input.empty()) {
    throw UserError(
        fmt::format("--controller-input '{}': known: estimate, truth", args.controller_input));
  }
  if (args.plan == "A") {
    flight.flight.ekf.plan = fusion::DelayPlan::kApplyOnArrival;
  } else if (args.plan == "B") {
    flight.flight.ekf.plan = fusion::DelayPlan::kReplay;
  } else if (args.plan == "C") {
    flight.flight.ekf.plan = fusion::DelayPlan::kFrameThenDeadReckon;
  } else if (!args.plan.empty()) {
    throw UserError(fmt::format("--plan '{}': known: A, B, C", args.plan));
  }
  const fs::path out =
      args.out.empty() ? fs::path("runs") / flight.scenario.name : fs::path(args.out);
  pipelines::PrepareRunFolder(out, args.overwrite || args.out.empty());

  pipelines::ProgressBar bar({.enabled = !args.no_progress, .label = flight.scenario.name});
  const pipelines::DroneFlightResult result = pipelines::RunDroneFlight(
      flight.scenario, flight.flight,
      [&bar](Timestamp done_ns, Timestamp total_ns) { bar.Update(done_ns, total_ns); });
  bar.Finish();
  const pipelines::DroneFlightMetrics metrics =
      pipelines::ComputeDroneFlightMetrics(result, flight.flight);
  pipelines::WriteDroneFlightRun(out, result, metrics, scenario_path);
  std::cout << pipelines::FormatDroneFlightSummary(metrics);
  std::cout << fmt::format("  run folder         {}\n", out.string());
  if (!args.no_figures) {
    const pipelines::FigureRun figures = pipelines::RunFigureScript(
        args.python, Resolve(kDronePlotScript, false, kDronePlotScript), out);
    std::cout << fmt::format("  figures            {}\n", figures.message);
  }
  std::cout << std::flush;
}
#endif

void RunFly(const FlyArgs& args) {
  pipelines::ScenarioOverrides overrides;
  if (args.duration_option != nullptr && args.duration_option->count() > 0) {
    overrides.duration_s = args.duration_s;
  }
  if (args.seed_option != nullptr && args.seed_option->count() > 0) overrides.seed = args.seed;
  const fs::path scenario_path = Resolve(args.scenario, true, kDefaultScenario);
#ifdef MAVIS_PIPELINES_DRONE_FLIGHT
  if (pipelines::IsDroneFlightScenario(scenario_path)) {
    RunDroneFly(args, scenario_path, overrides);
    return;
  }
#endif
  if (!args.controller_input.empty() || !args.plan.empty()) {
    throw UserError("--controller-input and --plan apply to `estimator: slam` flights only");
  }
  const pipelines::FlightScenario flight = pipelines::LoadFlightScenario(scenario_path, overrides);

  // Without --out the run goes to runs/<scenario>, replacing the previous run there.
  const fs::path out =
      args.out.empty() ? fs::path("runs") / flight.scenario.name : fs::path(args.out);
  pipelines::PrepareRunFolder(out, args.overwrite || args.out.empty());

  pipelines::ProgressBar bar({.enabled = !args.no_progress, .label = flight.scenario.name});
  const pipelines::VoFlightResult result = pipelines::RunVoFlight(
      flight.scenario, flight.flight,
      [&bar](Timestamp done_ns, Timestamp total_ns) { bar.Update(done_ns, total_ns); });
  bar.Finish();

  pipelines::FlightMetricsOptions metrics_options;
  metrics_options.settle_s = flight.flight.settle_s;
  metrics_options.camera_blackouts = flight.flight.camera_blackouts;
  metrics_options.mission = pipelines::MissionTypeName(flight.flight.mission.type);
  const pipelines::FlightMetrics metrics = pipelines::ComputeFlightMetrics(result, metrics_options);
  pipelines::WriteFlightRun(out, result, metrics, scenario_path);

  std::cout << pipelines::FormatFlightSummary(metrics);
  std::cout << fmt::format("  run folder         {}\n", out.string());
  if (!args.no_figures) {
    const pipelines::FigureRun figures =
        pipelines::RunFigureScript(args.python, Resolve(kPlotScript, false, kPlotScript), out);
    std::cout << fmt::format("  figures            {}\n", figures.message);
  }
  std::cout << std::flush;
}

}  // namespace

void RegisterFlyCommand(CLI::App& app) {
  auto args = std::make_shared<FlyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fly",
      "Fly a simulated quadrotor in closed loop on its own estimate (optical-flow VO, or "
      "monocular SLAM + EKF with `estimator: slam`)");
  // Not CLI11-checked: a missing file is an InputError (exit code 2) naming it.
  cmd->add_option("scenario", args->scenario, "scenario YAML file with a flight: section")
      ->capture_default_str();
  cmd->add_option("--out", args->out,
                  "run folder (default: runs/<scenario name>, replaced on every run)");
  cmd->add_flag("--overwrite", args->overwrite, "replace a previous run in --out");
  args->duration_option =
      cmd->add_option("--duration-s", args->duration_s, "simulated seconds (overrides the file)")
          ->check(CLI::PositiveNumber);
  args->seed_option = cmd->add_option("--seed", args->seed, "scenario seed (overrides the file)");
  cmd->add_flag("--no-figures", args->no_figures, "do not run the plot script");
  cmd->add_option("--python", args->python, "Python 3 with matplotlib for the figures")
      ->capture_default_str();
  cmd->add_flag("--no-progress", args->no_progress, "no progress bar on stderr");
  cmd->add_option("--controller-input", args->controller_input,
                  "SLAM flights: what the controller flies on, estimate or truth (the bound)");
  cmd->add_option("--plan", args->plan, "SLAM flights: EKF delay handling A, B or C");
  cmd->callback([args] { RunFly(*args); });
}

}  // namespace mavis::apps
