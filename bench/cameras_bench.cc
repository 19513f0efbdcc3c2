// Cost per point of the camera models (EuRoC radtan, TUM VI equidistant, pinhole) and of a
// full 752x480 undistortion map. Items are points (or map pixels): ns/point = 1e9 / items/s.

#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "mavis/base/rng.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/cameras/pinhole_equi_camera.h"
#include "mavis/cameras/pinhole_fit.h"
#include "mavis/cameras/pinhole_radtan_camera.h"
#include "mavis/cameras/undistortion.h"

namespace mavis {
namespace {

constexpr int kNumPoints = 1024;

std::unique_ptr<CameraModel> MakeCamera(int which) {
  switch (which) {
    case 0:  // EuRoC cam0
      return std::make_unique<PinholeRadtanCamera>(
          Eigen::Vector4d(458.654, 457.296, 367.215, 248.375),
          Eigen::Vector4d(-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05), 752, 480);
    case 1:  // TUM VI cam0
      return std::make_unique<PinholeEquiCamera>(
          Eigen::Vector4d(190.97847715128717, 190.9733070521226, 254.93170605935475,
                          256.8974428996504),
          Eigen::Vector4d(0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202,
                          0.00020293673591811182),
          512, 512);
    default:
      return std::make_unique<PinholeCamera>(Eigen::Vector4d(458.654, 457.296, 367.215, 248.375),
                                             752, 480);
  }
}

const char* kNames[] = {"radtan", "equi", "pinhole"};

// Pixels spread over the valid image and the points 1-10 m along their rays.
void MakeSamples(const CameraModel& camera, std::vector<Eigen::Vector2d>* pixels,
                 std::vector<Eigen::Vector3d>* points) {
  Rng rng(/*seed=*/7);
  while (static_cast<int>(pixels->size()) < kNumPoints) {
    const Eigen::Vector2d uv(rng.Uniform(0.0, camera.width() - 1.0),
                             rng.Uniform(0.0, camera.height() - 1.0));
    Eigen::Vector3d ray;
    if (!camera.Unproject(uv, &ray)) continue;
    pixels->push_back(uv);
    points->push_back(ray * rng.Uniform(1.0, 10.0));
  }
}

void SetPerPointCounters(benchmark::State& state, const CameraModel& camera, int items) {
  state.SetLabel(kNames[state.range(0)] + std::string(" ") + camera.model_name());
  state.SetItemsProcessed(state.iterations() * items);
  // CPU time per point, seconds with an SI prefix ("12.3n" = 12.3 ns).
  state.counters["time_per_point"] =
      benchmark::Counter(static_cast<double>(items), benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

void BM_Project(benchmark::State& state) {
  const auto camera = MakeCamera(static_cast<int>(state.range(0)));
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  MakeSamples(*camera, &pixels, &points);
  Eigen::Vector2d uv;
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) {
      benchmark::DoNotOptimize(camera->Project(p, &uv));
      benchmark::DoNotOptimize(uv);
    }
  }
  SetPerPointCounters(state, *camera, kNumPoints);
}
BENCHMARK(BM_Project)->DenseRange(0, 2);

void BM_ProjectWithJacobian(benchmark::State& state) {
  const auto camera = MakeCamera(static_cast<int>(state.range(0)));
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  MakeSamples(*camera, &pixels, &points);
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J;
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) {
      benchmark::DoNotOptimize(camera->Project(p, &uv, &J));
      benchmark::DoNotOptimize(J);
    }
  }
  SetPerPointCounters(state, *camera, kNumPoints);
}
BENCHMARK(BM_ProjectWithJacobian)->DenseRange(0, 2);

void BM_Unproject(benchmark::State& state) {
  const auto camera = MakeCamera(static_cast<int>(state.range(0)));
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  MakeSamples(*camera, &pixels, &points);
  Eigen::Vector3d ray;
  for (auto _ : state) {
    for (const Eigen::Vector2d& uv : pixels) {
      benchmark::DoNotOptimize(camera->Unproject(uv, &ray));
      benchmark::DoNotOptimize(ray);
    }
  }
  SetPerPointCounters(state, *camera, kNumPoints);
}
BENCHMARK(BM_Unproject)->DenseRange(0, 2);

// A full undistortion map to the balance-0 pinhole of the camera's size.
void BM_UndistortionMaps(benchmark::State& state) {
  const auto camera = MakeCamera(static_cast<int>(state.range(0)));
  const PinholeCamera target = FitPinholeCamera(*camera);
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeUndistortionMaps(*camera, target));
  }
  SetPerPointCounters(state, *camera, target.width() * target.height());
}
BENCHMARK(BM_UndistortionMaps)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mavis
