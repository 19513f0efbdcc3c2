// World throughput in simulated seconds per wall-clock second (the counter sim_s_per_s): a
// quadrotor flying a circle with its onboard controller on the floor scene, carrying
//   (a) IMU 200 Hz + sonar 25 Hz + ground truth 200 Hz (no camera), or
//   (b) the same plus one 320x240 grey downward camera at 30 Hz.
// One iteration is one StepTo of 100 ms of simulated time.

#include <memory>
#include <numbers>
#include <string>

#include <benchmark/benchmark.h>

#include "mavis/base/errors.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/sim/scene_generators.h"
#include "mavis/sim/trajectory_generators.h"
#include "mavis/sim/world.h"

namespace {

using namespace mavis;
using namespace mavis::sim;

constexpr Timestamp kStepNs = 100'000'000;

WorldOptions CircleFlight(bool camera) {
  CircleOptions circle;
  circle.center_world = Eigen::Vector3d(0.0, 0.0, 1.5);
  circle.radius_m = 2.0;
  circle.duration_s = 1e5;  // never ends within the benchmark
  VehicleOptions v;
  v.kind = VehicleKind::kQuadrotor;
  v.quadrotor_options.start_on_ground = false;
  v.quadrotor_options.T_world_body_initial = SE3d(SO3d(), Eigen::Vector3d(2.0, 0.0, 1.5));
  v.reference = std::make_shared<CircleTrajectory>(circle);
  v.sensors.imu = ImuModelOptions{.rate_hz = 200.0};
  v.sensors.sonar = RangeSensorOptions{.rate_hz = 25.0};
  v.sensors.ground_truth = GroundTruthOptions{.rate_hz = 200.0};
  if (camera) {
    CameraMount mount;
    mount.camera =
        std::make_shared<PinholeCamera>(Eigen::Vector4d(220.0, 220.0, 159.5, 119.5), 320, 240);
    mount.T_body_cam = SE3d(SO3d::RotX(std::numbers::pi), Eigen::Vector3d::Zero());
    mount.rate_hz = 30.0;
    v.sensors.cameras = {mount};
  }
  WorldOptions options;
  options.render_images = camera;
  options.vehicles = {v};
  return options;
}

void RunWorld(benchmark::State& state, bool camera) {
  const Scene scene = MakeFloorScene({.texel_scale = camera ? 1.0 : 0.25});
  std::unique_ptr<World> world;
  try {
    world = std::make_unique<World>(scene, CircleFlight(camera));
  } catch (const UserError& e) {
    state.SkipWithError(e.what());
    return;
  }
  std::int64_t measurements = 0;
  for (auto _ : state) {
    measurements += static_cast<std::int64_t>(world->Step(kStepNs).size());
  }
  state.counters["sim_s_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * ToSeconds(kStepNs), benchmark::Counter::kIsRate);
  state.counters["measurements_per_s"] =
      benchmark::Counter(static_cast<double>(measurements), benchmark::Counter::kIsRate);
}

void BM_WorldImuSonarTruth(benchmark::State& state) { RunWorld(state, false); }
BENCHMARK(BM_WorldImuSonarTruth)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WorldWithCamera320x240At30Hz(benchmark::State& state) { RunWorld(state, true); }
BENCHMARK(BM_WorldWithCamera320x240At30Hz)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
