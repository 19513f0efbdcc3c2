// mavis recon IMAGES_OR_DATASET --out RUN: image-based modeling (pipelines/recon_run.h). SIFT
// features, pair matching with geometric verification, incremental SfM (or known-pose SfM with
// --known-poses, or an existing COLMAP text model with --from-colmap), then the linear mesh MVS,
// fusion and Poisson surface. Writes the COLMAP text model, sparse.ply, the dense outputs,
// timings.csv and metrics.json (with pose errors when the dataset has ground-truth cameras).

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/pipelines/recon_run.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::apps {

namespace {

struct ReconArgs {
  std::string input;
  std::string out;
  std::string from_colmap;
  std::string known_poses;
  int max_size_px = 0;
  int max_features = 4000;
  std::string matching = "exhaustive";
  int overlap = 10;
  bool sparse_only = false;
  bool overwrite = false;
  bool no_progress = false;
  int threads = 2;
};

// One line per stage on a terminal: "  sfm       [##########----------]  12/24".
class StageBar {
 public:
  explicit StageBar(bool enabled) : enabled_(enabled && isatty(fileno(stderr))) {}
  ~StageBar() { End(); }
  void Update(const std::string& stage, int done, int total) {
    if (!enabled_) return;
    if (stage != stage_) {
      End();
      stage_ = stage;
    }
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    constexpr int kWidth = 30;
    const int cells = total > 0 ? kWidth * done / total : 0;
    std::fprintf(stderr, "\r  %-9s [%s%s] %5d/%d", stage.c_str(), std::string(cells, '#').c_str(),
                 std::string(kWidth - cells, '-').c_str(), done, total);
    std::fflush(stderr);
    drawn_ = true;
  }
  void End() {
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  bool enabled_;
  bool drawn_ = false;
  std::string stage_;
  std::chrono::steady_clock::time_point last_{};
};

void RunReconCommand(const ReconArgs& args) {
  pipelines::ReconRunOptions options;
  options.input.max_size_px = args.max_size_px;
  options.input.known_poses_tum = args.known_poses;
  options.from_colmap = args.from_colmap;
  options.sift.max_features = args.max_features;
  options.sift.num_threads = args.threads;
  options.matching.num_threads = args.threads;
  options.sfm.num_threads = args.threads;
  if (args.matching == "sequential") {
    options.matching.selection = recon::PairSelection::kSequential;
    options.matching.sequential_overlap = args.overlap;
  } else if (args.matching != "exhaustive") {
    throw InvalidOptions(
        fmt::format("--matching {}: must be exhaustive or sequential", args.matching));
  }
  options.dense = !args.sparse_only;
  pipelines::PrepareRunFolder(args.out, args.overwrite);
  pipelines::ReconRunResult result;
  {
    StageBar bar(!args.no_progress);
    result = pipelines::RunRecon(
        args.input, options,
        [&bar](const std::string& stage, int done, int total) { bar.Update(stage, done, total); });
  }
  pipelines::WriteReconRun(args.out, result);

  const recon::SfmReport& s = result.sfm;
  std::cout << fmt::format("recon of {} ({} images, calibration: {})\n", result.image_root.string(),
                           result.num_images, result.calibration_source);
  if (args.from_colmap.empty()) {
    std::cout << fmt::format("  features           {} ({:.0f} per image)\n", result.num_features,
                             static_cast<double>(result.num_features) / result.num_images);
    std::cout << fmt::format("  verified pairs     {} of {}\n", result.num_verified_pairs,
                             result.num_pairs);
  }
  std::cout << fmt::format("  registered         {} of {}\n", s.num_registered, s.num_images);
  std::cout << fmt::format("  sparse points      {} (mean track {:.1f})\n", s.num_points,
                           s.mean_track_length);
  std::cout << fmt::format("  reprojection       {:.3f} px mean\n", s.mean_reprojection_error_px);
  for (const std::string& line : s.unregistered)
    std::cout << "  not registered     " << line << "\n";
  if (result.accuracy && result.accuracy->ok) {
    const recon::SfmAccuracy& a = *result.accuracy;
    std::cout << fmt::format(
        "  vs ground truth    {} cameras: centre {:.4f} mean / {:.4f} max, rotation {:.3f} mean "
        "/ {:.3f} max deg, reprojection with the true cameras {:.2f} px mean\n",
        a.num_compared, a.mean_center_error, a.max_center_error, a.mean_rotation_error_deg,
        a.max_rotation_error_deg, a.mean_truth_reprojection_px);
  }
  std::string timings;
  for (const pipelines::StageTiming& t : result.timings) {
    timings += fmt::format("{}{} {:.2f} s", timings.empty() ? "" : ", ", t.stage, t.seconds);
  }
  std::cout << "  timings            " << timings << "\n";
  std::cout << "  run folder         " << args.out << "\n" << std::flush;
}

}  // namespace

void RegisterReconCommand(CLI::App& app) {
  auto args = std::make_shared<ReconArgs>();
  CLI::App* cmd = app.add_subcommand(
      "recon",
      "Image-based modeling: SfM (SIFT, verified matching, incremental BA) + linear mesh MVS");
  // Not CLI11-checked: a missing folder is an InputError (exit code 2) naming it.
  cmd->add_option("input", args->input,
                  "folder of images, or a dataset (Strecha, Middlebury) holding one")
      ->required();
  cmd->add_option("--out", args->out, "run folder (sparse/, sparse.ply, dense/, metrics.json)")
      ->required();
  cmd->add_option("--from-colmap", args->from_colmap,
                  "COLMAP text model (cameras/images/points3D.txt): skip SfM");
  cmd->add_option("--known-poses", args->known_poses,
                  "TUM file of T_world_cam: known-pose SfM with these poses as priors");
  cmd->add_option("--max-size", args->max_size_px, "downscale images to this longer side, px")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-features", args->max_features, "SIFT features per image")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--matching", args->matching, "exhaustive or sequential")->capture_default_str();
  cmd->add_option("--overlap", args->overlap, "sequential matching: next n images (with wrap)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args->threads, "worker threads")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--sparse-only", args->sparse_only, "stop after SfM (no MVS)");
  cmd->add_flag("--overwrite", args->overwrite, "replace a previous run in --out");
  cmd->add_flag("--no-progress", args->no_progress, "no progress bar on stderr");
  cmd->callback([args] { RunReconCommand(*args); });
}

}  // namespace mavis::apps
