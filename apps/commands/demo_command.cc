// `mavis demo`: a self-contained run of the evaluation pipeline with known answers. It flies a
// synthetic MAV figure-eight (60 s of 200 Hz ground truth), makes a 20 Hz "monocular" estimate
// of it in a frame of its own at half scale, with drift and noise of known size, writes both as
// TUM files and evaluates them exactly as `mavis eval ate --align sim3` and `mavis eval rpe` do.

#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <system_error>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "commands/eval_report.h"
#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/eval/synthetic_trajectory.h"

namespace mavis::apps {

namespace {

struct DemoArgs {
  std::string out = "runs/demo";
  std::uint64_t seed = 1;
};

// The estimate's errors. sigma * sqrt(3) is what the ATE should come out at without drift.
constexpr double kPositionNoiseM = 0.02;
constexpr double kRotationNoiseDeg = 0.5;
constexpr double kDriftMPerSqrtS = 0.003;
constexpr int kEstimateDecimation = 10;  // 200 Hz ground truth -> 20 Hz camera-rate estimate
constexpr double kStampJitterS = 0.002;  // estimate stamps are off by up to this much

void RunDemo(const DemoArgs& args) {
  const Trajectory groundtruth = eval::MakeFigureEightFlight({});

  // S_est_ref: the estimate's world is yawed by 30 deg, rolled by 5 deg, shifted, and at half
  // scale (what a monocular map initialised at the wrong depth looks like).
  const Sim3d S_est_ref(
      0.5, SO3d::RotZ(30.0 * std::numbers::pi / 180.0) * SO3d::RotX(5.0 * std::numbers::pi / 180.0),
      Eigen::Vector3d(2.0, -1.0, 0.5));
  const eval::TrajectoryPerturbation perturbation{
      .S_est_ref = S_est_ref,
      .position_noise_sigma_m = kPositionNoiseM,
      .rotation_noise_sigma_rad = kRotationNoiseDeg * std::numbers::pi / 180.0,
      .drift_sigma_m_per_sqrt_s = kDriftMPerSqrtS,
      .seed = args.seed};
  const Trajectory perturbed = eval::PerturbTrajectory(groundtruth, perturbation);
  Rng jitter(args.seed + 1000);
  Trajectory estimate;
  for (std::size_t k = 0; k < perturbed.size(); k += kEstimateDecimation) {
    StampedPose pose = perturbed[k];
    pose.t_ns += FromSeconds(jitter.Uniform(-kStampJitterS, kStampJitterS));
    estimate.push_back(pose);
  }

  const std::filesystem::path out = args.out;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw UserError(fmt::format("cannot create {}: {}", out.string(), ec.message()));
  io::WriteTrajectory(out / "groundtruth.tum", groundtruth, io::TrajectoryFormat::kTum);
  io::WriteTrajectory(out / "estimate.tum", estimate, io::TrajectoryFormat::kTum);
  spdlog::info("wrote {} ground-truth and {} estimate poses to {}", groundtruth.size(),
               estimate.size(), out.string());

  // Read back what was written, so the demo evaluates the files exactly as `mavis eval` would.
  const Trajectory reference = ReadTrajectoryForEval({out / "groundtruth.tum"});
  const Trajectory estimate_read = ReadTrajectoryForEval({out / "estimate.tum"});
  const EvalReport report{.reference_name = "groundtruth.tum",
                          .estimate_name = "estimate.tum",
                          .out_dir = out,
                          .figure = true};

  const eval::AteResult ate =
      RunAte(reference, estimate_read, {.alignment = {.mode = eval::AlignmentMode::kSim3}}, report);
  fmt::print("\n");
  eval::RpeOptions rpe_options;
  rpe_options.alignment.mode = eval::AlignmentMode::kSim3;  // metres of path need the scale
  rpe_options.delta = 1.0;
  rpe_options.delta_unit = eval::DeltaUnit::kMeters;
  RunRpe(reference, estimate_read, rpe_options, report);

  const double true_scale = 1.0 / S_est_ref.scale();
  const double scale = ate.match.alignment.S_ref_est.scale();
  const double rotation_error_deg =
      (ate.match.alignment.S_ref_est.rotation() * S_est_ref.rotation()).angle() * 180.0 /
      std::numbers::pi;
  fmt::print("\nknown answers\n");
  fmt::print("  scale S_ref_est   true {:.6f}   recovered {:.6f}   error {:+.3f} %\n", true_scale,
             scale, 100.0 * (scale / true_scale - 1.0));
  fmt::print("  frame rotation    error {:.4f} deg\n", rotation_error_deg);
  fmt::print(
      "  ATE rmse          {:.4f} m   (white noise alone: sigma sqrt(3) = {:.4f} m, "
      "plus a {:.3f} m/sqrt(s) random walk)\n",
      ate.translation_m.rmse, kPositionNoiseM * std::sqrt(3.0), kDriftMPerSqrtS);
  fmt::print("  APE rotation rmse {:.4f} deg (noise alone: sigma sqrt(3) = {:.4f} deg)\n",
             ate.rotation_deg.rmse, kRotationNoiseDeg * std::sqrt(3.0));
  fmt::print("run folder: {}\n", out.string());
}

}  // namespace

void RegisterDemoCommand(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Synthetic MAV flight + perturbed estimate, evaluated with ATE (sim3) and RPE");
  cmd->add_option("--out", args->out, "run folder")->capture_default_str();
  cmd->add_option("--seed", args->seed, "seed of the estimate's noise")->capture_default_str();
  cmd->callback([args] { RunDemo(*args); });
}

}  // namespace mavis::apps
