// mavis coslam DATASET: collaborative SLAM (coslam::CoSlamSystem, thesis ch. 5, through
// pipelines/coslam_dataset.h) on a recorded EuRoC/ASL dataset with several cameras: cam0 of every
// vehicle folder of a `mavis sim` multi-vehicle export (mav0, mav1, ...) by default, or the
// cameras named with --cameras (e.g. the stereo pair mav0/cam0,mav0/cam1). Writes the run folder
// (per-camera trajectories, map, health, timings, events, metrics.json; with ground truth the
// per-camera ATE report of `mavis eval` in eval/cam<i>/, metric and Sim(3)-aligned) and prints a
// summary.

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"

#ifdef MAVIS_PIPELINES_COSLAM_DATASET
#include "commands/eval_report.h"
#include "mavis/base/errors.h"
#include "mavis/pipelines/coslam_dataset.h"
#include "mavis/pipelines/marker_file.h"
#include "mavis/pipelines/progress_bar.h"
#include "mavis/pipelines/run_folder.h"
#endif

namespace mavis::apps {

#ifdef MAVIS_PIPELINES_COSLAM_DATASET

namespace {

namespace fs = std::filesystem;

struct CoslamArgs {
  std::string dataset;
  std::string cameras;
  std::string out;
  std::string start_poses = "groundtruth";
  double sync_tolerance_ms = 5.0;
  double start_s = 0.0;
  double duration_s = 0.0;
  std::uint64_t seed = 1;
  bool trust_start_poses = false;
  std::string markers;
  bool overwrite = false;
  bool no_eval = false;
  bool no_figure = false;
  bool no_progress = false;
};

// The ATE report of `mavis eval` per camera: out/eval/cam<i>/ (Sim3) and, for a metric map,
// out/eval/cam<i>_metric/ (no alignment).
void WriteEvalReports(const CoslamArgs& args, const pipelines::CoSlamDatasetResult& result) {
  for (std::size_t c = 0; c < result.cameras.size(); ++c) {
    const pipelines::CoSlamDatasetCamera& cam = result.cameras[c];
    if (cam.ground_truth.empty() || cam.estimate.size() < 3) continue;
    for (const bool metric : {false, true}) {
      if (metric && !result.metrics.metric_map) continue;
      EvalReport report;
      report.reference_name = fmt::format("cam{}_groundtruth.tum", c);
      report.estimate_name = fmt::format("cam{}_estimate.tum", c);
      report.out_dir =
          fs::path(args.out) / "eval" / fmt::format("cam{}{}", c, metric ? "_metric" : "");
      report.figure = !args.no_figure;
      eval::AteOptions ate;
      ate.association.max_diff_s = 1e-3;
      ate.alignment.mode = metric ? eval::AlignmentMode::kNone : eval::AlignmentMode::kSim3;
      try {
        RunAte(cam.ground_truth, cam.estimate, ate, report);
      } catch (const UserError& e) {  // e.g. a degenerate alignment of a standing camera
        std::cout << fmt::format("  no ATE report for {}: {}\n", cam.ref.Label(), e.what());
      }
    }
  }
}

void RunCoslam(const CoslamArgs& args) {
  pipelines::CoSlamDatasetOptions options;
  if (!args.cameras.empty()) options.cameras = pipelines::ParseCoSlamCameras(args.cameras);
  options.start_poses = pipelines::ParseCoSlamStartPoses(args.start_poses);
  options.sync_tolerance_s = args.sync_tolerance_ms * 1e-3;
  options.start_offset_s = args.start_s;
  options.duration_s = args.duration_s;
  options.coslam.seed = args.seed;
  options.coslam.init_trust_known_relative_pose = args.trust_start_poses;
  if (!args.markers.empty()) options.markers = pipelines::LoadMarkerFile(args.markers);
  options.Check();
  if (!args.out.empty()) pipelines::PrepareRunFolder(args.out, args.overwrite);

  pipelines::ProgressBar bar({.enabled = !args.no_progress, .label = "coslam"});
  const pipelines::CoSlamDatasetResult result = pipelines::RunCoSlamOnDataset(
      args.dataset, options,
      [&bar](Timestamp done_ns, Timestamp total_ns) { bar.Update(done_ns, total_ns); });
  bar.Finish();
  std::cout << pipelines::FormatCoSlamDatasetSummary(result);
  if (!args.out.empty()) {
    pipelines::WriteCoSlamDatasetRun(args.out, result);
    if (!args.no_eval) WriteEvalReports(args, result);
    std::cout << fmt::format("  run folder       {}\n", args.out);
  }
  std::cout << std::flush;
}

}  // namespace

void RegisterCoslamCommand(CLI::App& app) {
  auto args = std::make_shared<CoslamArgs>();
  CLI::App* cmd = app.add_subcommand(
      "coslam",
      "Collaborative SLAM on a recorded multi-camera EuRoC/ASL dataset (mav0, mav1, ...)");
  // Not CLI11-checked: a missing folder is an InputError (exit code 2) naming it.
  cmd->add_option("dataset", args->dataset, "EuRoC/ASL dataset root (mav0/, mav1/, ...)")
      ->required();
  cmd->add_option("--cameras", args->cameras,
                  "MAV/CAMERA list, e.g. mav0/cam0,mav1/cam0 or mav0/cam0,mav0/cam1 (default: "
                  "cam0 of every mav folder)");
  cmd->add_option("--out", args->out,
                  "run folder (cam<i>_estimate.tum, map.ply, health.csv, timing.csv, events.txt, "
                  "metrics.json, eval/)");
  cmd->add_option("--start-poses", args->start_poses,
                  "groundtruth: cameras start at the ground truth (or, one vehicle without it, "
                  "at their calibrated mounts: a metric map); none: map up to scale")
      ->check(CLI::IsMember({"groundtruth", "none"}))
      ->capture_default_str();
  cmd->add_option("--markers", args->markers,
                  "AprilTag marker file (id, size, world pose; docs/coslam.md): the run's poses "
                  "and map end in the markers' world frame");
  cmd->add_flag("--trust-start-poses", args->trust_start_poses,
                "initialise at the start poses' relative pose as it is (no essential matrix); "
                "for exact start poses, not for a calibration the images disagree with");
  cmd->add_option("--sync-tolerance-ms", args->sync_tolerance_ms,
                  "frames of different cameras farther apart are not one step")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--start-s", args->start_s, "start, seconds after the first step")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--duration-s", args->duration_s, "seconds to run (default: to the end)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->seed, "seed of the RANSAC stages")->capture_default_str();
  cmd->add_flag("--overwrite", args->overwrite, "replace a previous run in --out");
  cmd->add_flag("--no-eval", args->no_eval, "no ATE reports in out/eval");
  cmd->add_flag("--no-figure", args->no_figure, "no ATE figures");
  cmd->add_flag("--no-progress", args->no_progress, "no progress bar on stderr");
  cmd->callback([args] { RunCoslam(*args); });
}

#else  // the coslam and slam modules are not built

void RegisterCoslamCommand(CLI::App& /*app*/) {}

#endif

}  // namespace mavis::apps
