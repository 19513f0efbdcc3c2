// mavis vo DATASET --out DIR: runs the ch. 3 estimator (AHRS + downward optical-flow VO + KF,
// pipelines/vo_dataset_run.h) open-loop on a recorded EuRoC-format dataset with a downward
// camera, imu0 and sonar0 (e.g. `mavis sim scenarios/floor_lawnmower.yaml --out DIR`), and
// writes estimate.tum, frames.csv, timing.csv and metrics.json; with the dataset's ground truth
// also groundtruth.tum and the errors against it (and figures, as `mavis fly` draws them).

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
#include "mavis/pipelines/vo_dataset_run.h"

namespace mavis::apps {

namespace {

namespace fs = std::filesystem;

constexpr const char* kPlotScript = "scripts/plot_flight.py";

struct VoArgs {
  std::string dataset;
  std::string out;
  std::string camera;
  std::string sonar;
  double start_s = 0.0;
  double duration_s = 0.0;
  bool overwrite = false;
  bool no_figures = false;
  bool no_progress = false;
  std::string python = "/usr/bin/python3";
};

fs::path PlotScript() {
  const fs::path path = kPlotScript;
#ifdef MAVIS_SOURCE_DIR
  if (!fs::exists(path)) return fs::path(MAVIS_SOURCE_DIR) / kPlotScript;
#endif
  return path;
}

void RunVo(const VoArgs& args) {
  pipelines::VoDatasetRunOptions options;
  options.camera = args.camera;
  options.sonar = args.sonar;
  options.start_offset_s = args.start_s;
  options.duration_s = args.duration_s;
  pipelines::PrepareRunFolder(args.out, args.overwrite);

  pipelines::ProgressBar bar({.enabled = !args.no_progress, .label = "vo"});
  const pipelines::VoDatasetRunResult result = pipelines::RunVoOnDataset(
      args.dataset, options,
      [&bar](Timestamp done_ns, Timestamp total_ns) { bar.Update(done_ns, total_ns); });
  bar.Finish();
  pipelines::WriteVoDatasetRun(args.out, result);

  const pipelines::VoDatasetMetrics& m = result.metrics;
  std::cout << fmt::format("vo on {} ({} + {}): {} frames, {:.1f} s, {:.0f} frames/s\n",
                           args.dataset, result.camera, result.sonar, result.counts.frames,
                           m.duration_s, result.frames_per_s);
  std::string statuses;
  for (const auto& [name, count] : result.counts.vo_status) {
    statuses += fmt::format("{}{} {}", statuses.empty() ? "" : ", ", name, count);
  }
  std::cout << fmt::format("  VO frames          {}\n", statuses);
  if (m.has_ground_truth) {
    std::cout << fmt::format("  velocity RMSE      {:.3f} m/s (filter), {:.3f} m/s (raw VO)\n",
                             m.velocity_rmse_mps, m.vo_velocity_rmse_mps);
    std::cout << fmt::format("  position drift     {:.3f} m = {:.2f} % of {:.2f} m\n",
                             m.final_position_error_m, m.drift_percent, m.distance_m);
    std::cout << fmt::format("  ATE                {:.3f} m, {:.3f} m SE(3)-aligned\n",
                             m.ate_rmse_m, m.ate_se3_rmse_m);
  } else {
    std::cout << "  no ground truth in the dataset: no errors\n";
  }
  std::cout << fmt::format("  run folder         {}\n", args.out);
  if (!args.no_figures) {
    const pipelines::FigureRun figures =
        pipelines::RunFigureScript(args.python, PlotScript(), args.out);
    std::cout << fmt::format("  figures            {}\n", figures.message);
  }
  std::cout << std::flush;
}

}  // namespace

void RegisterVoCommand(CLI::App& app) {
  auto args = std::make_shared<VoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "vo", "Downward optical-flow VO + KF open-loop on an EuRoC dataset with sonar0");
  // Not CLI11-checked: a missing folder is an InputError (exit code 2) naming it.
  cmd->add_option("dataset", args->dataset, "EuRoC folder (root or mav folder)")->required();
  cmd->add_option("--out", args->out, "run folder (estimate.tum, metrics.json, ...)")->required();
  cmd->add_option("--camera", args->camera, "camera folder (default: the first camera)");
  cmd->add_option("--sonar", args->sonar, "range folder (default: the first, e.g. sonar0)");
  cmd->add_option("--start-s", args->start_s, "start, seconds after the first stamp")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--duration-s", args->duration_s, "seconds to run (default: to the end)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--overwrite", args->overwrite, "replace a previous run in --out");
  cmd->add_flag("--no-figures", args->no_figures, "do not run scripts/plot_flight.py");
  cmd->add_option("--python", args->python, "Python 3 with matplotlib for the figures")
      ->capture_default_str();
  cmd->add_flag("--no-progress", args->no_progress, "no progress bar on stderr");
  cmd->callback([args] { RunVo(*args); });
}

}  // namespace mavis::apps
