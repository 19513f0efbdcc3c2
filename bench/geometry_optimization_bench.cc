// Costs of the geometry optimisers at the sizes their callers use: pose-only optimisation of a
// tracked frame, triangulation of a new map point, local BA (slam) and global BA (recon SfM).
// Scenes are seeded and built outside the timed loops.

#include <cmath>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include "mavis/base/rng.h"
#include "mavis/geometry/bundle_adjustment.h"
#include "mavis/geometry/pose_optimizer.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/triangulation.h"

namespace mavis {
namespace {

constexpr double kFocalPx = 500.0;

Eigen::Vector3d UnitVector(Rng& rng) { return rng.Gaussian3().normalized(); }

SE3d RandomPose(Rng& rng) {
  return {SO3d::Exp(std::numbers::pi * rng.Uniform() * UnitVector(rng)), rng.Gaussian3(3.0)};
}

SE3d Perturb(Rng& rng, const SE3d& T, double angle_rad, double translation_m) {
  SE3d::Tangent delta;
  delta << translation_m * UnitVector(rng), angle_rad * UnitVector(rng);
  return T * SE3d::Exp(delta);
}

Eigen::Vector3d PointInView(Rng& rng, const SE3d& T_cam_world) {
  const double depth = rng.Uniform(2.0, 8.0);
  return T_cam_world.inverse() *
         Eigen::Vector3d(rng.Uniform(-0.6, 0.6) * depth, rng.Uniform(-0.6, 0.6) * depth, depth);
}

Eigen::Vector2d Project(const SE3d& T_cam_world, const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d p = T_cam_world * p_world;
  return p.head<2>() / p.z();
}

Eigen::Vector2d PixelNoise(Rng& rng, double sigma_px) {
  return Eigen::Vector2d(rng.Gaussian(0.0, sigma_px), rng.Gaussian(0.0, sigma_px)) / kFocalPx;
}

// A tracked frame: 200 points, 1 px noise, 10 % outliers, start 2 deg / 5 cm off (a
// constant-velocity prediction).
void BM_OptimizePose(benchmark::State& state) {
  Rng rng(/*seed=*/1);
  const SE3d T_truth = RandomPose(rng);
  std::vector<PoseObservation> observations(state.range(0));
  for (std::size_t i = 0; i < observations.size(); ++i) {
    PoseObservation& obs = observations[i];
    obs.point_world = PointInView(rng, T_truth);
    obs.x_normalized = Project(T_truth, obs.point_world) + PixelNoise(rng, 1.0);
    if (i % 10 == 0) obs.x_normalized += Eigen::Vector2d(20.0, -15.0) / kFocalPx;
  }
  const SE3d T_initial = Perturb(rng, T_truth, 2.0 * std::numbers::pi / 180.0, 0.05);
  PoseOptimizerOptions options;
  options.focal_px = kFocalPx;
  int iterations = 0;
  for (auto _ : state) {
    const PoseOptimizerResult result = OptimizePose(T_initial, observations, options);
    iterations = result.num_iterations;
    benchmark::DoNotOptimize(result);
  }
  state.counters["lm_iterations"] = iterations;
}
BENCHMARK(BM_OptimizePose)->Arg(50)->Arg(200)->Arg(1000)->Unit(benchmark::kMicrosecond);

// A new map point: views spread over 1 m at 5 m depth, 1 px noise.
void BM_TriangulatePoint(benchmark::State& state) {
  Rng rng(/*seed=*/2);
  const int num_views = static_cast<int>(state.range(0));
  constexpr int kPool = 64;
  std::vector<std::vector<SE3d>> poses(kPool);
  std::vector<std::vector<Eigen::Vector2d>> x(kPool);
  for (int k = 0; k < kPool; ++k) {
    const Eigen::Vector3d point = rng.Gaussian3();
    for (int i = 0; i < num_views; ++i) {
      const SE3d T_world_cam(SO3d::Exp(0.05 * rng.Gaussian3()),
                             point + Eigen::Vector3d(static_cast<double>(i) / num_views, 0, -5));
      poses[k].push_back(T_world_cam.inverse());
      x[k].push_back(Project(poses[k].back(), point) + PixelNoise(rng, 1.0));
    }
  }
  TriangulationOptions options;
  options.focal_px = kFocalPx;
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(TriangulatePoint(poses[k], x[k], options));
    k = (k + 1) % kPool;
  }
}
BENCHMARK(BM_TriangulatePoint)->Arg(2)->Arg(5)->Unit(benchmark::kMicrosecond);

// Cameras every `spacing_m` along x looking along +z at points 4-10 m deep spread over the
// same stretch; 1 px noise; start 1 deg / 5 cm (poses, all but the first num_exact) and 5 cm
// (points) off. Process CPU time counts Ceres' worker threads too.
BundleProblem MakeBundleProblem(int num_poses, int num_points, double spacing_m, int num_exact,
                                std::uint64_t seed) {
  Rng rng(seed);
  std::vector<SE3d> T_cam_world;
  for (int i = 0; i < num_poses; ++i) {
    const SE3d T_world_cam(SO3d::Exp(0.05 * rng.Gaussian3()),
                           Eigen::Vector3d(spacing_m * i, rng.Gaussian(0.0, 0.1), 0.0));
    T_cam_world.push_back(T_world_cam.inverse());
  }
  const double length_m = spacing_m * (num_poses - 1);
  std::vector<Eigen::Vector3d> points;
  for (int j = 0; j < num_points; ++j) {
    points.emplace_back(rng.Uniform(-2.0, length_m + 2.0), rng.Uniform(-2.5, 2.5),
                        rng.Uniform(4.0, 10.0));
  }
  BundleProblem problem;
  for (int i = 0; i < num_poses; ++i) {
    for (int j = 0; j < num_points; ++j) {
      const Eigen::Vector3d p = T_cam_world[i] * points[j];
      if (p.z() < 1.0 || (p.head<2>() / p.z()).cwiseAbs().maxCoeff() > 0.7) continue;
      problem.observations.push_back({.pose_index = i,
                                      .point_index = j,
                                      .x_normalized = p.head<2>() / p.z() + PixelNoise(rng, 1.0)});
    }
  }
  for (int i = 0; i < num_poses; ++i) {
    problem.T_cam_world.push_back(i < num_exact ? T_cam_world[i]
                                                : Perturb(rng, T_cam_world[i], 0.0175, 0.05));
  }
  for (const Eigen::Vector3d& p : points)
    problem.points_world.push_back(p + 0.03 * rng.Gaussian3());
  return problem;
}

void RunBundleBenchmark(benchmark::State& state, const BundleProblem& problem,
                        const BundleOptions& options) {
  BundleReport report;
  for (auto _ : state) {
    state.PauseTiming();
    BundleProblem copy = problem;
    state.ResumeTiming();
    report = AdjustBundle(&copy, options);
    benchmark::DoNotOptimize(copy);
  }
  state.counters["observations"] = static_cast<double>(problem.observations.size());
  state.counters["ceres_iterations"] = report.num_iterations;
  state.counters["final_rms_px"] = report.final_rms_px;
  state.counters["ok"] = report.success ? 1 : 0;
  state.SetLabel(report.message.substr(report.message.rfind("; ") + 2));  // the linear solver
}

// slam's local BA: 7 keyframes (the two oldest fixed), 500 points.
void BM_AdjustBundleLocal(benchmark::State& state) {
  BundleProblem problem = MakeBundleProblem(7, 500, 0.3, /*num_exact=*/2, /*seed=*/3);
  problem.pose_fixed.assign(7, 0);
  problem.pose_fixed[0] = problem.pose_fixed[1] = 1;
  BundleOptions options;
  options.focal_px = kFocalPx;
  options.max_iterations = 10;
  options.num_threads = static_cast<int>(state.range(0));
  RunBundleBenchmark(state, problem, options);
}
BENCHMARK(BM_AdjustBundleLocal)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// recon's global BA: 100 images, 5000 points (free gauge).
void BM_AdjustBundleSfm(benchmark::State& state) {
  const BundleProblem problem = MakeBundleProblem(100, 5000, 1.0, /*num_exact=*/1, /*seed=*/4);
  BundleOptions options;
  options.focal_px = kFocalPx;
  options.max_iterations = 30;
  options.num_threads = static_cast<int>(state.range(0));
  RunBundleBenchmark(state, problem, options);
}
BENCHMARK(BM_AdjustBundleSfm)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace
}  // namespace mavis
