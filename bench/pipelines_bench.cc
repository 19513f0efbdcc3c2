// Export speed of `mavis sim`: 2 s of the room scene flown on a 1.5 m circle by a kinematic
// vehicle with an EuRoC-like 752x480 radtan camera at 20 Hz (grey PNG), a 200 Hz IMU, ground
// truth, navdata, sonar and altimeter. Counters:
//   MB_per_s           bytes written / whole export wall time (scene generation included)
//   MB_per_s_stream    bytes written / time of the streaming loop (render, encode, write)
//   sim_s_per_wall_s   simulated seconds per wall second (whole export, and _stream)
// Arg 0 exports without images (sensor streams only), arg 1 with them.

#include <filesystem>
#include <memory>
#include <numbers>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "mavis/base/errors.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/pipelines/sim_export.h"
#include "mavis/sim/trajectory_generators.h"

namespace {

namespace fs = std::filesystem;
using namespace mavis;

sim::Scenario RoomCircle(double duration_s) {
  sim::Scenario scenario;
  scenario.name = "bench_room_circle";
  scenario.scene.generator = "room";
  scenario.duration_ns = FromSeconds(duration_s);
  sim::CircleOptions circle;
  circle.center_world = Eigen::Vector3d(0.0, 0.0, 1.5);
  circle.radius_m = 1.5;
  circle.speed_mps = 1.0;
  circle.ramp_s = 0.0;
  circle.duration_s = 60.0;
  sim::VehicleOptions vehicle;
  vehicle.name = "mav0";
  vehicle.kind = sim::VehicleKind::kKinematic;
  vehicle.reference = std::make_shared<sim::CircleTrajectory>(circle);
  CameraParameters euroc;  // EuRoC MAV cam0
  euroc.camera_model = "pinhole";
  euroc.distortion_model = "radtan";
  euroc.intrinsics = {458.654, 457.296, 367.215, 248.375};
  euroc.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  euroc.width = 752;
  euroc.height = 480;
  sim::CameraMount mount;
  mount.name = "cam0";
  mount.camera = CreateCamera(euroc);
  Eigen::Matrix3d R_body_cam;  // optical axis along body x, image rows down (body -z)
  R_body_cam.col(0) = -Eigen::Vector3d::UnitY();
  R_body_cam.col(1) = -Eigen::Vector3d::UnitZ();
  R_body_cam.col(2) = Eigen::Vector3d::UnitX();
  mount.T_body_cam = SE3d(SO3d::FromMatrix(R_body_cam), Eigen::Vector3d(0.1, 0.0, 0.0));
  vehicle.sensors.cameras.push_back(mount);
  vehicle.sensors.imu = sim::ImuModelOptions{};
  vehicle.sensors.sonar = sim::RangeSensorOptions{};
  vehicle.sensors.altimeter = sim::AltimeterOptions{};
  vehicle.sensors.navdata = sim::NavdataModelOptions{};
  vehicle.sensors.ground_truth = sim::GroundTruthOptions{};
  scenario.world.vehicles.push_back(vehicle);
  return scenario;
}

void BM_ExportRoomCircle(benchmark::State& state) {
  const sim::Scenario scenario = RoomCircle(/*duration_s=*/2.0);
  const fs::path out = fs::temp_directory_path() / "mavis_bench_pipelines_export";
  pipelines::SimExportOptions options;
  options.overwrite = true;
  options.write_images = state.range(0) != 0;
  double mb = 0.0, wall_s = 0.0, stream_s = 0.0, sim_s = 0.0, images = 0.0;
  for (auto _ : state) {
    try {
      const pipelines::SimExportSummary summary = pipelines::ExportScenario(scenario, out, options);
      mb += summary.megabytes();
      wall_s += summary.wall_time_s;
      stream_s += summary.wall_time_s - summary.setup_time_s;
      sim_s += summary.simulated_s;
      images += static_cast<double>(summary.num_images);
    } catch (const mavis::UserError& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
  fs::remove_all(out);
  if (wall_s <= 0.0) return;
  state.counters["MB"] = mb / static_cast<double>(state.iterations());
  state.counters["MB_per_s"] = mb / wall_s;
  state.counters["MB_per_s_stream"] = mb / stream_s;
  state.counters["sim_s_per_wall_s"] = sim_s / wall_s;
  state.counters["sim_s_per_wall_s_stream"] = sim_s / stream_s;
  state.counters["frames_per_s_stream"] = images / stream_s;
}
BENCHMARK(BM_ExportRoomCircle)
    ->ArgName("images")
    ->Arg(1)
    ->Arg(0)
    ->Iterations(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
