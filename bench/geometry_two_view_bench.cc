// Costs of the two-view and PnP solvers on synthetic scenes (640x480, f = 500 px): the
// five-point minimal solve, E-RANSAC and PnP-RANSAC on 300 points with 30 % outliers at 1 px
// noise, and the full two-view initialisation with model selection.

#include <array>
#include <cstddef>
#include <vector>

#include <benchmark/benchmark.h>

#include "mavis/base/rng.h"
#include "mavis/geometry/essential.h"
#include "mavis/geometry/pnp.h"
#include "mavis/geometry/two_view_geometry.h"
#include "two_view_scene.h"

namespace mavis {
namespace {

using testing::kFocalPx;

void BM_EssentialFivePoint(benchmark::State& state) {
  constexpr std::size_t kPool = 64;
  Rng rng(1);
  std::vector<testing::TwoViewScene> scenes;
  for (std::size_t i = 0; i < kPool; ++i) {
    scenes.push_back(testing::MakeGeneralScene(rng, 5, testing::RandomSmallMotion(rng, 0.5)));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(EssentialFivePoint(scenes[i].x1, scenes[i].x2));
    i = (i + 1) % kPool;
  }
}
BENCHMARK(BM_EssentialFivePoint);

void BM_EstimateEssential(benchmark::State& state) {
  Rng rng(2);
  testing::TwoViewScene scene = testing::MakeGeneralScene(rng, static_cast<int>(state.range(0)),
                                                          testing::RandomSmallMotion(rng, 0.5));
  testing::Corrupt(rng, &scene, 1.0, 0.3);
  EssentialOptions options;
  int iterations = 0;
  for (auto _ : state) {
    const EssentialResult r = EstimateEssential(scene.x1, scene.x2, options);
    iterations = r.num_iterations;
    benchmark::DoNotOptimize(r.model);
  }
  state.counters["ransac_iterations"] = iterations;
}
BENCHMARK(BM_EstimateEssential)->Arg(300)->Unit(benchmark::kMillisecond);

void BM_EstimateTwoViewGeometry(benchmark::State& state) {
  Rng rng(3);
  testing::TwoViewScene scene = testing::MakeGeneralScene(
      rng, 300, SE3d(SO3d::Exp(Eigen::Vector3d(0.02, 0.05, 0.0)), Eigen::Vector3d(0.5, 0, 0.1)));
  testing::Corrupt(rng, &scene, 1.0, 0.3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(EstimateTwoViewGeometry(scene.x1, scene.x2, {}).T_2_1);
  }
}
BENCHMARK(BM_EstimateTwoViewGeometry)->Unit(benchmark::kMillisecond);

void BM_SolveP3P(benchmark::State& state) {
  constexpr std::size_t kPool = 64;
  Rng rng(4);
  std::vector<std::array<Eigen::Vector3d, 3>> bearings(kPool), points(kPool);
  for (std::size_t p = 0; p < kPool; ++p) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d X((rng.Uniform(0, 640) - 320) / kFocalPx,
                              (rng.Uniform(0, 480) - 240) / kFocalPx, 1.0);
      bearings[p][k] = X;
      points[p][k] = X * rng.Uniform(2.0, 8.0) + Eigen::Vector3d(1.0, 2.0, 3.0);
    }
    // Camera at (-1, -2, -3) in world, axis-aligned: points_world = X_cam + (1, 2, 3).
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SolveP3P(bearings[i], points[i]));
    i = (i + 1) % kPool;
  }
}
BENCHMARK(BM_SolveP3P);

void BM_EstimatePnp(benchmark::State& state) {
  Rng rng(5);
  std::vector<Eigen::Vector2d> x;
  std::vector<Eigen::Vector3d> X_world;
  const SE3d T_world_cam(SO3d::Exp(Eigen::Vector3d(0.3, -0.2, 0.1)), Eigen::Vector3d(1, 2, 3));
  for (int i = 0; i < state.range(0); ++i) {
    const Eigen::Vector3d ray((rng.Uniform(0, 640) - 320) / kFocalPx,
                              (rng.Uniform(0, 480) - 240) / kFocalPx, 1.0);
    const Eigen::Vector3d X_cam = ray * rng.Uniform(2.0, 10.0);
    Eigen::Vector2d obs = X_cam.hnormalized();
    if (rng.Uniform() < 0.3) {
      obs = Eigen::Vector2d((rng.Uniform(0, 640) - 320) / kFocalPx,
                            (rng.Uniform(0, 480) - 240) / kFocalPx);
    } else {
      obs += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) / kFocalPx;
    }
    x.push_back(obs);
    X_world.push_back(T_world_cam * X_cam);
  }
  int iterations = 0;
  for (auto _ : state) {
    const PnpResult r = EstimatePnp(x, X_world, {});
    iterations = r.num_iterations;
    benchmark::DoNotOptimize(r.T_cam_world);
  }
  state.counters["ransac_iterations"] = iterations;
}
BENCHMARK(BM_EstimatePnp)->Arg(300)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mavis
