// mavis slam DATASET: the monocular keyframe SLAM of thesis ch. 4 (slam::SlamSystem, through
// pipelines/slam_run.h) on an EuRoC/ASL dataset (mav0/cam0, e.g. one written by `mavis sim
// scenarios/room_slam_medium.yaml --out DIR`) or a KITTI odometry sequence, frames in time order.
// Writes the run folder (frames.tum, keyframes.tum, map.ply, health.csv, timings.csv,
// metrics.json; groundtruth.tum and the Sim(3)-aligned ATE/RPE report of `mavis eval` in eval/
// when the dataset has ground truth) and prints the targets with the measured numbers.

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"

#ifdef MAVIS_PIPELINES_SLAM
#include "commands/eval_report.h"
#include "mavis/base/errors.h"
#include "mavis/pipelines/progress_bar.h"
#include "mavis/pipelines/run_folder.h"
#include "mavis/pipelines/slam_run.h"
#endif

namespace mavis::apps {

#ifdef MAVIS_PIPELINES_SLAM

namespace {

namespace fs = std::filesystem;

struct SlamArgs {
  std::string dataset;
  std::string camera;
  std::string mav_folder;
  std::string out;
  bool single_thread = false;
  std::string save_map;
  std::string load_map;
  std::vector<std::string> black_frames;
  std::string map_colour = "age";
  double start_s = 0.0;
  double duration_s = 0.0;
  std::uint64_t seed = 1;
  bool overwrite = false;
  bool no_eval = false;
  bool no_figure = false;
  bool no_progress = false;
};

// The ATE/RPE report of `mavis eval` (eval_report.h) on the per-frame trajectory, in out/eval.
void WriteEvalReport(const SlamArgs& args, const pipelines::SlamRunResult& result) {
  const pipelines::SlamRunMetrics& m = result.metrics;
  if (!m.has_ground_truth) return;
  if (!m.frames.ok) {
    std::cout << fmt::format("  no ATE/RPE report: {}\n", m.frames.reason);
    return;
  }
  EvalReport report;
  report.reference_name = "groundtruth.tum";
  report.estimate_name = "frames.tum";
  report.out_dir = fs::path(args.out) / "eval";
  report.figure = !args.no_figure;
  eval::AteOptions ate;
  ate.association.max_diff_s = 1e-3;
  ate.alignment.mode = eval::AlignmentMode::kSim3;
  RunAte(result.ground_truth, result.frame_trajectory, ate, report);
  eval::RpeOptions rpe;
  rpe.association = ate.association;
  rpe.alignment.mode = eval::AlignmentMode::kSim3;
  rpe.delta = m.rpe_delta_frames;  // the metrics' pairs: one second apart
  rpe.delta_unit = eval::DeltaUnit::kFrames;
  try {
    RunRpe(result.ground_truth, result.frame_trajectory, rpe, report);
  } catch (const UserError& e) {  // e.g. fewer poses than one delta
    std::cout << fmt::format("  no RPE report: {}\n", e.what());
  }
}

void RunSlam(const SlamArgs& args) {
  pipelines::SlamRunOptions options;
  options.dataset.camera = args.camera;
  options.dataset.mav_folder = args.mav_folder;
  options.slam.mapping_thread = !args.single_thread;
  options.slam.seed = args.seed;
  options.start_offset_s = args.start_s;
  options.duration_s = args.duration_s;
  options.load_map = args.load_map;
  options.save_map = args.save_map;
  for (const std::string& text : args.black_frames) {
    options.black_frames.push_back(pipelines::ParseBlackFrames(text));
  }
  const pipelines::MapColouring colouring = pipelines::ParseMapColouring(args.map_colour);
  options.Check();
  if (!args.out.empty()) pipelines::PrepareRunFolder(args.out, args.overwrite);

  pipelines::ProgressBar bar({.enabled = !args.no_progress, .label = "slam"});
  const pipelines::SlamRunResult result = pipelines::RunSlamOnDataset(
      args.dataset, options,
      [&bar](Timestamp done_ns, Timestamp total_ns) { bar.Update(done_ns, total_ns); });
  bar.Finish();
  std::cout << pipelines::FormatSlamSummary(result);
  if (!args.save_map.empty()) {
    std::cout << fmt::format("  map saved        {} ({} keyframes, {} points)\n", args.save_map,
                             result.metrics.num_keyframes, result.metrics.num_map_points);
  }
  if (!args.out.empty()) {
    pipelines::WriteSlamRun(args.out, result, colouring);
    if (!args.no_eval) WriteEvalReport(args, result);
    std::cout << fmt::format("  run folder       {}\n", args.out);
  }
  std::cout << std::flush;
}

}  // namespace

void RegisterSlamCommand(CLI::App& app) {
  auto args = std::make_shared<SlamArgs>();
  CLI::App* cmd = app.add_subcommand(
      "slam", "Monocular keyframe SLAM on an EuRoC/ASL or KITTI odometry image sequence");
  // Not CLI11-checked: a missing folder is an InputError (exit code 2) naming it.
  cmd->add_option("dataset", args->dataset,
                  "EuRoC folder (root or mav folder) or KITTI root / sequences/NN folder")
      ->required();
  cmd->add_option("--camera", args->camera,
                  "camera: EuRoC folder (default: the first, cam0); KITTI cam0..cam3");
  cmd->add_option("--mav", args->mav_folder, "EuRoC vehicle folder of a dataset root (mav0)");
  cmd->add_option("--out", args->out,
                  "run folder (frames.tum, keyframes.tum, map.ply, health.csv, timings.csv, "
                  "metrics.json, eval/)");
  cmd->add_flag("--single-thread", args->single_thread,
                "map in the tracking thread: identical results run to run");
  cmd->add_option("--save-map", args->save_map, "write the map at the end to this file");
  cmd->add_option("--load-map", args->load_map,
                  "start from this saved map: the first frames relocalise into it");
  cmd->add_option("--black-frames", args->black_frames,
                  "T0:DURATION (s after the first image): replace those frames by black ones; "
                  "repeatable")
      ->take_all();
  cmd->add_option("--map-colour", args->map_colour, "map.ply colours: age or uncertainty")
      ->check(CLI::IsMember({"age", "uncertainty"}))
      ->capture_default_str();
  cmd->add_option("--start-s", args->start_s, "start, seconds after the first image")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--duration-s", args->duration_s, "seconds to run (default: to the end)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->seed, "seed of the RANSAC stages")->capture_default_str();
  cmd->add_flag("--overwrite", args->overwrite, "replace a previous run in --out");
  cmd->add_flag("--no-eval", args->no_eval, "no ATE/RPE report in out/eval");
  cmd->add_flag("--no-figure", args->no_figure, "no ATE/RPE figures");
  cmd->add_flag("--no-progress", args->no_progress, "no progress bar on stderr");
  cmd->callback([args] { RunSlam(*args); });
}

#else  // the slam module is not built

void RegisterSlamCommand(CLI::App& /*app*/) {}

#endif

}  // namespace mavis::apps
