// Frames per second of the camera simulation on the `room` scene, and Embree rays per second.
//
// Mesa's llvmpipe renders on LP_NUM_THREADS threads (default: all cores). This program sets it to
// 1 unless it is already set, so the numbers are "one core"; run with LP_NUM_THREADS=2 for two.

#include <cstdlib>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "mavis/cameras/camera_factory.h"
#include "mavis/sim/camera_renderer.h"
#include "mavis/sim/embree_ray_caster.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/scene_generators.h"

namespace mavis::sim {
namespace {

const Scene& Room() {
  static const Scene scene = MakeRoomScene({.seed = 1});
  return scene;
}

GlRenderer* Renderer() {
  static const std::unique_ptr<GlRenderer> renderer = [] {
    setenv("LP_NUM_THREADS", "1", /*overwrite=*/0);
    return GlRenderer::Create(Room());
  }();
  return renderer.get();
}

constexpr int kSizes[][2] = {{160, 120}, {320, 240}, {640, 360}, {752, 480}};

std::shared_ptr<const CameraModel> Camera(int size_index, bool distorted) {
  const int w = kSizes[size_index][0];
  const int h = kSizes[size_index][1];
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = distorted ? "radtan" : "none";
  p.intrinsics = {0.61 * w, 0.61 * w, 0.5 * w - 0.5, 0.5 * h - 0.5};
  if (distorted) p.distortion = {-0.28, 0.074, 0.0002, -0.0001};
  p.width = w;
  p.height = h;
  return CreateCamera(p);
}

// A camera walking along the room at 1 m/s, 1.5 m above the floor, looking along +x.
SE3d PoseAt(Timestamp t_ns) {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  const double s = std::fmod(ToSeconds(t_ns), 4.0);
  return SE3d(SO3d::RotZ(0.3 * std::sin(s)) * SO3d::FromMatrix(R),
              Eigen::Vector3d(-4.0 + s, -1.0, 1.5));
}

// range(0): size index; range(1): 0 pinhole, 1 radtan remap; range(2): motion-blur sub-frames.
void BM_RenderGrey(benchmark::State& state) {
  GlRenderer* renderer = Renderer();
  if (renderer == nullptr) {
    state.SkipWithError("no OpenGL context");
    return;
  }
  CameraRenderOptions options;
  const int samples = static_cast<int>(state.range(2));
  if (samples > 1) {
    options.exposure_time_s = 0.01;
    options.motion_blur_samples = samples;
  }
  CameraRenderer camera(renderer, Camera(static_cast<int>(state.range(0)), state.range(1) == 1),
                        options);
  Timestamp t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(camera.Render(PoseAt, t).grey.data);
    t += 33'000'000;
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(std::to_string(kSizes[state.range(0)][0]) + "x" +
                 std::to_string(kSizes[state.range(0)][1]) +
                 (state.range(1) ? " radtan" : " pinhole") +
                 (samples > 1 ? " blur" + std::to_string(samples) : ""));
}
BENCHMARK(BM_RenderGrey)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {1, 4, 8}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RenderGreyAndDepth(benchmark::State& state) {
  GlRenderer* renderer = Renderer();
  if (renderer == nullptr) {
    state.SkipWithError("no OpenGL context");
    return;
  }
  CameraRenderer camera(renderer, Camera(2, state.range(0) == 1));
  Timestamp t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(camera.Render(PoseAt, t, {.grey = true, .depth = true}).depth.data);
    t += 33'000'000;
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(state.range(0) ? "640x360 radtan" : "640x360 pinhole");
}
BENCHMARK(BM_RenderGreyAndDepth)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderColour(benchmark::State& state) {
  GlRenderer* renderer = Renderer();
  if (renderer == nullptr) {
    state.SkipWithError("no OpenGL context");
    return;
  }
  CameraRenderer camera(renderer, Camera(2, false));
  Timestamp t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(camera.Render(PoseAt, t, {.grey = false, .colour = true}).colour.data);
    t += 33'000'000;
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel("640x360 pinhole");
}
BENCHMARK(BM_RenderColour)->Unit(benchmark::kMillisecond)->UseRealTime();

// One primary ray per pixel of a 640x360 pinhole, single thread.
void BM_EmbreeRays(benchmark::State& state) {
  static const EmbreeRayCaster caster(Room());
  const auto camera = Camera(2, false);
  Timestamp t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(caster.CastDepthImage(*camera, PoseAt(t)).data);
    t += 33'000'000;
  }
  const double rays = static_cast<double>(state.iterations()) * camera->width() * camera->height();
  state.counters["rays_per_s"] = benchmark::Counter(rays, benchmark::Counter::kIsRate);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EmbreeRays)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BuildRoomScene(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(MakeRoomScene({.seed = 2}).num_triangles());
}
BENCHMARK(BM_BuildRoomScene)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace mavis::sim
