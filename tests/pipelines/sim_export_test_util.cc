#include "sim_export_test_util.h"

#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>

#include <fmt/format.h>

#include "mavis/cameras/camera_factory.h"
#include "mavis/sim/trajectory_generators.h"

namespace mavis::pipelines::testing {

namespace fs = std::filesystem;

sim::Scenario MakeTinyScenario(const TinyScenarioOptions& options) {
  sim::Scenario scenario;
  scenario.name = "tiny";
  scenario.scene.generator = options.scene;
  scenario.scene.generator_options.texel_scale = 0.25;
  scenario.duration_ns = FromSeconds(options.duration_s);
  CameraParameters parameters;
  parameters.camera_model = "pinhole";
  parameters.distortion_model = "none";
  parameters.intrinsics = {100.0, 100.0, 79.5, 59.5};
  parameters.width = 160;
  parameters.height = 120;
  const std::shared_ptr<const CameraModel> camera = CreateCamera(parameters);
  for (int v = 0; v < options.num_vehicles; ++v) {
    sim::CircleOptions circle;
    circle.center_world = Eigen::Vector3d(3.0 * v, 0.0, 1.5);
    circle.radius_m = 1.0;
    circle.speed_mps = 0.5;
    circle.ramp_s = 0.0;
    circle.duration_s = 60.0;
    sim::VehicleOptions vehicle;
    vehicle.name = fmt::format("mav{}", v);
    vehicle.kind = sim::VehicleKind::kKinematic;
    vehicle.reference = std::make_shared<sim::CircleTrajectory>(circle);
    sim::CameraMount mount;
    mount.name = "cam0";
    mount.camera = camera;
    // Looking straight down: camera z along body -z, camera x along body x.
    mount.T_body_cam = SE3d(SO3d::RotX(std::numbers::pi), Eigen::Vector3d(0.05, 0.0, -0.02));
    mount.rate_hz = 20.0;
    mount.outputs.grey = options.grey;
    mount.outputs.colour = options.colour;
    mount.outputs.depth = options.depth;
    vehicle.sensors.cameras.push_back(mount);
    vehicle.sensors.imu = sim::ImuModelOptions{};
    vehicle.sensors.sonar = sim::RangeSensorOptions{};
    vehicle.sensors.altimeter = sim::AltimeterOptions{};
    vehicle.sensors.navdata = sim::NavdataModelOptions{};
    vehicle.sensors.ground_truth = sim::GroundTruthOptions{};
    scenario.world.vehicles.push_back(vehicle);
  }
  return scenario;
}

std::map<std::string, std::string> ReadTree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    files[fs::relative(entry.path(), root).generic_string()] =
        std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  return files;
}

}  // namespace mavis::pipelines::testing
