#include "mavis/sim/scenario.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/sim/moving_target.h"
#include "mavis/sim/reference_trajectory.h"
#include "mavis/sim/world.h"
#include "test_support.h"

namespace mavis::sim {
namespace {

using mavis::testing::MatrixNear;
using mavis::testing::PoseNear;
using mavis::testing::WriteTestFile;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kDeg = std::numbers::pi / 180.0;

const std::vector<std::string> kShipped = {
    "room_circle", "room_figure_eight", "room_smooth_random", "floor_lawnmower",
    "floor_hover", "arena_target",      "structure_orbit"};

std::filesystem::path ShippedPath(const std::string& name) {
  return std::filesystem::path("scenarios") / (name + ".yaml");
}

// A minimal valid scenario with `vehicle` as its only vehicle (indented list entry).
std::string WithVehicle(const std::string& vehicle, const std::string& extra = "") {
  return "duration_s: 5\nscene: {generator: room}\n" + extra + "vehicles:\n" + vehicle;
}

Scenario Parse(const std::string& text, const std::string& name = "x.yaml") {
  return ParseScenarioYaml(text, WriteTestFile(name, text));
}

// Scenes take a second or two each at full texture density: built-in ones are built at a
// quarter of it (the same code and geometry), and each scene at most once.
const Scene& CachedScene(const Scenario& scenario) {
  static std::map<std::string, Scene> cache;
  const std::string key =
      scenario.scene.file.empty() ? scenario.scene.generator : scenario.scene.file.string();
  auto it = cache.find(key);
  if (it == cache.end()) {
    Scenario quick = scenario;
    quick.scene.generator_options.texel_scale = 0.25;
    it = cache.emplace(key, BuildScenarioScene(quick)).first;
  }
  return it->second;
}

TEST(ShippedScenarios, LoadAndBuildTheirScenesAndWorlds) {
  for (const std::string& name : kShipped) {
    SCOPED_TRACE(name);
    const Scenario s = LoadScenarioYaml(ShippedPath(name));
    EXPECT_EQ(s.name, name);
    EXPECT_GT(s.duration_ns, 0);
    EXPECT_LE(s.duration_ns, FromSeconds(60.0));  // moderate: exports stay quick
    ASSERT_FALSE(s.world.vehicles.empty());
    for (const VehicleOptions& v : s.world.vehicles) {
      for (const CameraMount& c : v.sensors.cameras) {
        // Moderate cameras: at most 752x480 at 20 Hz or the same pixel rate.
        EXPECT_LE(c.rate_hz * c.camera->width() * c.camera->height(), 752.0 * 480.0 * 20.0);
      }
    }
    WorldOptions options = s.world;
    options.render_images = false;
    EXPECT_NO_THROW({ World world(CachedScene(s), options); });
  }
}

TEST(ShippedScenarios, RoomCircleHasTheDocumentedSetup) {
  const Scenario s = LoadScenarioYaml(ShippedPath("room_circle"));
  EXPECT_EQ(s.duration_ns, FromSeconds(20.0));
  EXPECT_EQ(s.scene.generator, "room");
  EXPECT_TRUE(s.world.render_images);
  ASSERT_EQ(s.world.vehicles.size(), 1u);
  const VehicleOptions& v = s.world.vehicles[0];
  EXPECT_EQ(v.kind, VehicleKind::kQuadrotor);
  EXPECT_EQ(v.quadrotor.name, "ardrone2");
  EXPECT_DOUBLE_EQ(v.quadrotor.mass_kg, 0.420);
  ASSERT_TRUE(v.reference);
  // In the air at the circle's start point (centre + radius along x, moved by the excitation),
  // heading along the tangent turned 90 deg outwards: +x.
  EXPECT_FALSE(v.quadrotor_options.start_on_ground);
  const FlatOutput start = v.reference->Evaluate(0.0);
  EXPECT_THAT(v.quadrotor_options.T_world_body_initial,
              PoseNear(SE3d(SO3d::RotZ(start.yaw_rad), start.p_world), 1e-6));
  EXPECT_THAT(start.p_world, MatrixNear(Eigen::Vector3d(1.0, -0.8, 1.5), 0.1));
  EXPECT_NEAR(start.yaw_rad, 0.0, 4 * kDeg);
  ASSERT_EQ(v.sensors.cameras.size(), 1u);
  const CameraMount& cam = v.sensors.cameras[0];
  EXPECT_EQ(cam.camera->model_name(), "pinhole-radtan");
  EXPECT_EQ(cam.camera->width(), 752);
  EXPECT_EQ(cam.camera->height(), 480);
  EXPECT_DOUBLE_EQ(cam.camera->parameters().intrinsics[0], 458.654);
  EXPECT_DOUBLE_EQ(cam.rate_hz, 20.0);
  // EuRoC's cam0 looks along the body's x within 1.5 deg, image x to the body's right.
  const Eigen::Matrix3d R = cam.T_body_cam.rotation().matrix();
  EXPECT_GT(R.col(2).x(), std::cos(1.5 * kDeg));
  EXPECT_LT(R.col(0).y(), -0.99);
  ASSERT_TRUE(v.sensors.imu && v.sensors.altimeter && v.sensors.navdata && v.sensors.ground_truth);
  EXPECT_DOUBLE_EQ(v.sensors.imu->rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(v.sensors.imu->noise.gyro_noise_density, 1.6968e-4);  // ADIS16448
}

TEST(ShippedScenarios, WorldStepsHalfASecondWithoutImages) {
  const Scenario s = LoadScenarioYaml(ShippedPath("room_circle"));
  WorldOptions options = s.world;
  options.render_images = false;
  World world(CachedScene(s), options);
  int num_imu = 0;
  for (const WorldMeasurement& m : world.StepTo(FromSeconds(0.5))) num_imu += m.sensor == "imu0";
  EXPECT_NEAR(num_imu, 100, 1);  // 200 Hz
  // The onboard controller flies the circle: after 0.5 s of a 2 s ramp it is still near start.
  const Eigen::Vector3d p = world.VehicleState(0).T_world_body.translation();
  EXPECT_LT((p - Eigen::Vector3d(1.0, -0.8, 1.5)).norm(), 0.2);
}

TEST(ScenarioYaml, ReadsPresetsOverridesAndStarts) {
  const Scenario s = Parse(R"(name: test
duration_s: 12.5
seed: 7
scene: {generator: floor, seed: 3, texel_scale: 0.5}
render_images: false
flight: {anything: [1, 2, 3], the: {pipelines: read}}
vehicles:
  - name: mav0
    type: quadrotor
    preset: ultralight_50g
    params: {command_latency_s: 0.05, mass_kg: 0.06, limits: {max_tilt_deg: 15}}
    start: {position: [1, 2, 0], yaw_deg: 90}
    sensors:
      cameras:
        - {name: down, preset: downward_160x120, rate_hz: 30}
        - name: front
          model: pinhole-equi
          resolution: [320, 240]
          intrinsics: [160, 160, 159.5, 119.5]
          distortion: [0.01, 0.002, 0, 0]
          T_body_sensor: {matrix: [0, 0, 1, 0.1,  -1, 0, 0, 0,  0, -1, 0, 0,  0, 0, 0, 1]}
          exposure_time_s: 0.01
          colour: true
          grey: false
      sonar: {rate_hz: 25, noise_sigma_m: 0.02}
      imu: {seed: 5, gyroscope_noise_density: 0.001}
  - name: robot
    type: ground_robot
    params: {max_linear_speed_mps: 0.3}
    start: {position: [-1, 0.5], yaw_deg: 45}
targets:
  - {name: t0, path: waypoints, waypoints: [[0, 0], [1, 0], [1, 1]], speed_mps: 0.2, start_s: 2}
)");
  EXPECT_EQ(s.name, "test");
  EXPECT_EQ(s.duration_ns, 12'500'000'000);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.scene.generator, "floor");
  EXPECT_EQ(s.scene.generator_options.seed, 3u);
  EXPECT_DOUBLE_EQ(s.scene.generator_options.texel_scale, 0.5);
  EXPECT_FALSE(s.world.render_images);
  ASSERT_EQ(s.world.vehicles.size(), 2u);

  const VehicleOptions& q = s.world.vehicles[0];
  EXPECT_EQ(q.quadrotor.name, "ultralight_50g");
  EXPECT_DOUBLE_EQ(q.quadrotor.command_latency_s, 0.05);
  EXPECT_DOUBLE_EQ(q.quadrotor.mass_kg, 0.06);
  EXPECT_DOUBLE_EQ(q.quadrotor.limits.max_tilt_rad, 15 * kDeg);
  EXPECT_DOUBLE_EQ(q.quadrotor.arm_length_m, 0.05);  // from the preset
  EXPECT_FALSE(q.reference);
  EXPECT_TRUE(q.quadrotor_options.start_on_ground);  // no trajectory: waits on the floor
  EXPECT_THAT(q.quadrotor_options.T_world_body_initial,
              PoseNear(SE3d(SO3d::RotZ(90 * kDeg), Eigen::Vector3d(1, 2, 0)), 1e-12));

  ASSERT_EQ(q.sensors.cameras.size(), 2u);
  const CameraMount& down = q.sensors.cameras[0];
  EXPECT_EQ(down.camera->width(), 160);
  EXPECT_DOUBLE_EQ(down.rate_hz, 30.0);  // explicit key over the preset's 60 Hz
  EXPECT_THAT(down.T_body_cam.rotation().matrix().col(2),
              MatrixNear(Eigen::Vector3d(0, 0, -1), 1e-12));  // looks straight down
  EXPECT_THAT(down.T_body_cam.rotation().matrix().col(1),
              MatrixNear(Eigen::Vector3d(-1, 0, 0), 1e-12));  // image up = forward
  const CameraMount& front = q.sensors.cameras[1];
  EXPECT_EQ(front.camera->model_name(), "pinhole-equi");
  EXPECT_THAT(front.T_body_cam.translation(), MatrixNear(Eigen::Vector3d(0.1, 0, 0), 1e-12));
  // Row-major: the columns of R are camera x = body -y (right), camera z = body x (forward).
  EXPECT_THAT(front.T_body_cam.rotation().matrix().col(2),
              MatrixNear(Eigen::Vector3d(1, 0, 0), 1e-12));
  EXPECT_THAT(front.T_body_cam.rotation().matrix().col(0),
              MatrixNear(Eigen::Vector3d(0, -1, 0), 1e-12));
  EXPECT_DOUBLE_EQ(front.render.exposure_time_s, 0.01);
  EXPECT_GE(front.latency_s, 0.005);  // defaults to the half exposure
  EXPECT_TRUE(front.outputs.colour);
  EXPECT_FALSE(front.outputs.grey);
  ASSERT_TRUE(q.sensors.sonar && q.sensors.imu);
  EXPECT_FALSE(q.sensors.altimeter);
  EXPECT_DOUBLE_EQ(q.sensors.sonar->noise_sigma_m, 0.02);
  EXPECT_DOUBLE_EQ(q.sensors.imu->noise.gyro_noise_density, 0.001);
  EXPECT_DOUBLE_EQ(q.sensors.imu->noise.accel_noise_density, 2.0e-3);  // EuRoC default kept

  // Seeds: the documented mix of scenario seed, vehicle index, sensor name and own seed.
  EXPECT_EQ(q.sensors.imu->seed, ScenarioSensorSeed(7, 0, "imu0", 5));
  EXPECT_EQ(q.sensors.sonar->seed, ScenarioSensorSeed(7, 0, "sonar0", 2));
  EXPECT_EQ(down.render.sensor.seed, ScenarioSensorSeed(7, 0, "down", 1));

  const VehicleOptions& g = s.world.vehicles[1];
  EXPECT_EQ(g.kind, VehicleKind::kGroundRobot);
  EXPECT_DOUBLE_EQ(g.ground_robot.max_linear_speed_mps, 0.3);
  EXPECT_DOUBLE_EQ(g.ground_robot.wheel_base_m, 0.258);  // iRobot Create
  EXPECT_DOUBLE_EQ(g.ground_robot_options.x_m, -1.0);
  EXPECT_DOUBLE_EQ(g.ground_robot_options.y_m, 0.5);
  EXPECT_DOUBLE_EQ(g.ground_robot_options.yaw_rad, 45 * kDeg);

  ASSERT_EQ(s.world.targets.size(), 1u);
  const MovingTargetOptions& t = s.world.targets[0].motion;
  EXPECT_EQ(t.path, TargetPath::kWaypoints);
  ASSERT_EQ(t.waypoints.size(), 3u);
  EXPECT_THAT(t.waypoints[2], MatrixNear(Eigen::Vector2d(1, 1), 0.0));
  EXPECT_EQ(t.start_ns, 2'000'000'000);
  EXPECT_EQ(s.world.targets[0].mesh, "target");
}

TEST(ScenarioSeeds, OneNumberChangesEveryStreamAndNoTwoSensorsShare) {
  const std::uint64_t a = ScenarioSensorSeed(1, 0, "imu0", 1);
  EXPECT_EQ(a, ScenarioSensorSeed(1, 0, "imu0", 1));  // reproducible
  EXPECT_NE(a, ScenarioSensorSeed(2, 0, "imu0", 1));
  EXPECT_NE(a, ScenarioSensorSeed(1, 1, "imu0", 1));
  EXPECT_NE(a, ScenarioSensorSeed(1, 0, "sonar0", 1));
  EXPECT_NE(a, ScenarioSensorSeed(1, 0, "imu0", 2));

  const std::string vehicle =
      "  - {name: a, type: quadrotor, sensors: {imu: {}, navdata: {}, altimeter: {}}}\n"
      "  - {name: b, type: quadrotor, sensors: {imu: {}}}\n";
  const Scenario one = Parse(WithVehicle(vehicle, "seed: 1\n"));
  const Scenario two = Parse(WithVehicle(vehicle, "seed: 2\n"));
  const SensorSuite& a1 = one.world.vehicles[0].sensors;
  EXPECT_NE(a1.imu->seed, two.world.vehicles[0].sensors.imu->seed);
  EXPECT_NE(a1.navdata->seed, two.world.vehicles[0].sensors.navdata->seed);
  EXPECT_NE(a1.imu->seed, one.world.vehicles[1].sensors.imu->seed);
  EXPECT_NE(a1.imu->seed, a1.altimeter->seed);
}

TEST(ScenarioYaml, QuadrotorWithTrajectoryStartsInTheAirAtItsStartPose) {
  const Scenario s = Parse(
      WithVehicle("  - name: mav0\n"
                  "    type: quadrotor\n"
                  "    trajectory: {type: hover, position_world: [1, -2, 1.2], yaw_deg: 30}\n"));
  const VehicleOptions& v = s.world.vehicles[0];
  ASSERT_TRUE(v.reference);
  EXPECT_DOUBLE_EQ(v.reference->duration_s(), 5.0);  // the scenario's duration
  EXPECT_FALSE(v.quadrotor_options.start_on_ground);
  EXPECT_THAT(v.quadrotor_options.v_world_initial, MatrixNear(Eigen::Vector3d::Zero(), 0.0));
  EXPECT_THAT(v.quadrotor_options.T_world_body_initial,
              PoseNear(SE3d(SO3d::RotZ(30 * kDeg), Eigen::Vector3d(1, -2, 1.2)), 1e-9));

  // An explicit start wins: on the ground under the trajectory's start point.
  const Scenario g =
      Parse(WithVehicle("  - name: mav0\n"
                        "    type: quadrotor\n"
                        "    start: {on_ground: true}\n"
                        "    trajectory: {type: hover, position_world: [1, -2, 1.2]}\n"));
  EXPECT_TRUE(g.world.vehicles[0].quadrotor_options.start_on_ground);
  EXPECT_THAT(g.world.vehicles[0].quadrotor_options.T_world_body_initial.translation(),
              MatrixNear(Eigen::Vector3d(1, -2, 1.2), 1e-12));
}

TEST(ScenarioYaml, ReadsEveryTrajectoryType) {
  const std::vector<std::pair<std::string, double>> cases = {
      {"{type: circle, center_world: [0, 0, 2], radius_m: 2, speed_mps: 1, ramp_s: 1, "
       "start_angle_deg: 90, yaw: {mode: face_center}}",
       5.0},
      {"{type: figure_eight, half_width_m: 1.5, half_depth_m: 1, speed_mps: 0.5, duration_s: 8, "
       "yaw: constant}",
       8.0},
      {"{type: lawnmower, start_world: [0, 0, 1], row_length_m: 2, row_spacing_m: 0.5, "
       "num_rows: 2, speed_mps: 0.5}",
       -1.0},
      {"{type: smooth_random, num_waypoints: 4, seed: 3, excitation: {amplitude_m: 0.05, "
       "yaw_amplitude_deg: 2, frequency_hz: 1}}",
       -1.0},
  };
  for (const auto& [trajectory, duration_s] : cases) {
    SCOPED_TRACE(trajectory);
    const Scenario s =
        Parse(WithVehicle("  - {name: k, type: kinematic, trajectory: " + trajectory + "}\n"));
    const VehicleOptions& v = s.world.vehicles[0];
    EXPECT_EQ(v.kind, VehicleKind::kKinematic);
    ASSERT_TRUE(v.reference);
    if (duration_s > 0) {
      EXPECT_DOUBLE_EQ(v.reference->duration_s(), duration_s);
    }
    EXPECT_GT(v.reference->duration_s(), 1.0);
  }
  // Circle at 90 deg: starts at centre + radius along y, facing the centre (yaw -90 deg).
  const Scenario c =
      Parse(WithVehicle("  - {name: q, type: quadrotor, trajectory: " + cases[0].first + "}\n"));
  EXPECT_THAT(c.world.vehicles[0].quadrotor_options.T_world_body_initial,
              PoseNear(SE3d(SO3d::RotZ(-90 * kDeg), Eigen::Vector3d(0, 2, 2)), 1e-6));
  // type: none is closed loop.
  const Scenario none =
      Parse(WithVehicle("  - {name: q, type: quadrotor, trajectory: {type: none}}\n"));
  EXPECT_FALSE(none.world.vehicles[0].reference);
}

TEST(ScenarioYaml, ResolvesASceneFileAgainstTheScenarioFolder) {
  const std::filesystem::path dir = mavis::testing::TestTempDir() / "scenario_folder";
  std::filesystem::create_directories(dir / "scenes");
  std::ofstream(dir / "scenes" / "tiny.yaml")
      << "name: tiny\ntextures: [{name: t, kind: noise, size_m: [1, 1], texels_per_metre: 32}]\n"
         "materials: [{name: m, texture: t}]\n"
         "meshes: [{name: floor, primitive: quad, size: [4, 4], material: m}]\n";
  const std::filesystem::path file = dir / "s.yaml";
  std::ofstream(file) << "duration_s: 5\nscene: {file: scenes/tiny.yaml}\nvehicles:\n"
                         "  - {name: mav0, type: quadrotor}\n";
  const Scenario s = LoadScenarioYaml(file);
  EXPECT_TRUE(s.scene.generator.empty());
  EXPECT_EQ(s.scene.file, dir / "scenes" / "tiny.yaml");
  const Scene scene = BuildScenarioScene(s);
  EXPECT_EQ(scene.name, "tiny");
  ASSERT_EQ(scene.meshes.size(), 1u);
}

struct BadCase {
  std::string text;
  std::string where;  // file:line
  std::string what;
};

TEST(ScenarioYaml, RejectsBadInputNamingFileAndLine) {
  const std::string head = "duration_s: 5\nscene: {generator: room}\nvehicles:\n";
  const std::vector<BadCase> cases = {
      {"duration_s: 5\nscene: {generator: room}\ncolour: red\nvehicles: []\n", "x.yaml:3",
       "unknown key 'colour'"},
      {"scene: {generator: room}\nvehicles:\n  - {name: a, type: quadrotor}\n", "x.yaml:1",
       "needs 'duration_s'"},
      {"duration_s: five\nscene: {generator: room}\n", "x.yaml:1", "'duration_s' must be a number"},
      {"duration_s: -1\nscene: {generator: room}\n", "x.yaml:1", "must be > 0"},
      {"duration_s: 5\nseed: -1\nscene: {generator: room}\n", "x.yaml:2",
       "'seed' must be a non-negative integer"},
      {"duration_s: 5\nscene: {generator: moon}\n", "x.yaml:2", "unknown scene generator 'moon'"},
      {"duration_s: 5\nscene: {file: a.yaml, generator: room}\n", "x.yaml:2", "either 'file'"},
      {"duration_s: 5\nscene:\n  generator: room\n  markers:\n"
       "    - {id: 3, size_m: 0.4, position_world: [0, 0, 1], facing_world: [0, 0, 1]}\n",
       "x.yaml:5", "facing_world with a horizontal part"},
      {"duration_s: 5\nscene:\n  generator: room\n  markers:\n"
       "    - {id: 3, size_m: 0.4, facing_world: [0, 1, 0]}\n",
       "x.yaml:5", "needs 'position_world'"},
      {head + "  - name: a\n    type: quadrotor\n    preset: zeppelin\n", "x.yaml:6",
       "unknown quadrotor preset 'zeppelin'"},
      {head + "  - name: a\n    type: blimp\n", "x.yaml:5", "unknown vehicle type 'blimp'"},
      {head + "  - name: a\n    type: quadrotor\n    wings: 2\n", "x.yaml:6",
       "unknown key 'wings' in vehicle"},
      {head + "  - {type: quadrotor}\n", "x.yaml:4", "vehicle needs 'name'"},
      {head + "  - name: a\n    type: kinematic\n", "x.yaml:4",
       "a kinematic vehicle needs a trajectory"},
      {head + "  - name: a\n    type: kinematic\n    trajectory: {type: none}\n", "x.yaml:6",
       "a kinematic vehicle needs a trajectory"},
      {head + "  - name: a\n    type: kinematic\n    trajectory: {type: hover}\n"
              "    start: {position: [0, 0, 1]}\n",
       "x.yaml:7", "'start' is not used by a kinematic vehicle"},
      {head + "  - name: a\n    type: quadrotor\n    trajectory:\n      type: spiral\n", "x.yaml:7",
       "unknown trajectory type 'spiral'"},
      {head + "  - name: a\n    type: quadrotor\n    trajectory:\n      type: circle\n"
              "      radius: 2\n",
       "x.yaml:8", "unknown key 'radius' in circle trajectory"},
      {head + "  - name: a\n    type: quadrotor\n    trajectory:\n      type: figure_eight\n"
              "      yaw: face_center\n",
       "x.yaml:7", "kFaceCenter"},
      {head + "  - name: a\n    type: quadrotor\n    trajectory: {type: circle, yaw: sideways}\n",
       "x.yaml:6", "unknown yaw mode 'sideways'"},
      {head + "  - name: a\n    type: quadrotor\n    sensors:\n      imu:\n        rate_hz: -200\n",
       "x.yaml:8", "'rate_hz' must be > 0"},
      {head + "  - name: a\n    type: quadrotor\n    sensors:\n      imu: {rate_hz: [200]}\n",
       "x.yaml:7", "'rate_hz' must be a number"},
      {head + "  - name: a\n    type: quadrotor\n    sensors:\n      cameras:\n"
              "        - {name: c, preset: hubble}\n",
       "x.yaml:8", "unknown camera preset 'hubble'"},
      {head + "  - name: a\n    type: quadrotor\n    sensors:\n      cameras:\n"
              "        - {name: c, model: pinhole}\n",
       "x.yaml:8", "needs 'resolution'"},
      {head + "  - name: a\n    type: quadrotor\n    sensors:\n      cameras:\n"
              "        - {name: c, preset: euroc_cam0, model: omni}\n",
       "x.yaml:8", "unknown camera model 'omni'"},
      {head + "  - name: a\n    type: quadrotor\n    sensors:\n      cameras:\n"
              "        - {name: c, preset: euroc_cam0, exposure_time_s: 0.02, latency_s: 0.001}\n",
       "x.yaml:8", "latency_s = 0.001"},
      {head +
           "  - name: a\n    type: quadrotor\n    sensors:\n      cameras:\n"
           "        - name: c\n          preset: euroc_cam0\n"
           "          T_body_sensor: {matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1]}\n",
       "x.yaml:10", "not a rigid transform"},
      {head + "  - name: a\n    type: quadrotor\n    sensors: {imu: {}, lidar: {}}\n", "x.yaml:6",
       "unknown key 'lidar' in sensors"},
      {head + "  - name: a\n    type: quadrotor\n    params: {mass_kg: 0}\n", "x.yaml:6",
       "'mass_kg' must be > 0"},
      {head + "  - name: a\n    type: ground_robot\n    trajectory: {type: hover}\n", "x.yaml:6",
       "a ground robot takes no trajectory"},
      {head + "  - {name: a, type: quadrotor}\n  - {name: a, type: quadrotor}\n", "x.yaml:5",
       "two vehicles are named 'a'"},
      {head + "  - {name: a, type: quadrotor, seed: -1}\n", "x.yaml:4", "unknown key 'seed'"},
      {head + "  - {name: a, type: quadrotor}\ntargets:\n  - {path: spiral}\n", "x.yaml:6",
       "unknown target path 'spiral'"},
      {head + "  - {name: a, type: quadrotor}\ntargets:\n  - {path: waypoints}\n", "x.yaml:6",
       "needs 'waypoints'"},
      {"duration_s: 5\nscene: {generator: room}\nvehicles: [\n", "x.yaml:", "YAML syntax"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.text);
    EXPECT_THAT([&] { Parse(c.text); },
                ThrowsMessage<InputError>(AllOf(HasSubstr(c.where), HasSubstr(c.what))));
  }
}

TEST(ScenarioYaml, RejectsAMissingFile) {
  EXPECT_THAT([] { LoadScenarioYaml("scenarios/no_such_scenario.yaml"); },
              ThrowsMessage<InputError>(HasSubstr("no_such_scenario.yaml: cannot open")));
}

// Samples every shipped scenario's references and targets at 10 Hz into a CSV for
// scripts/plot_scenarios.py (docs/figures/sim_scenarios.png); written to the test's temp folder,
// and to $MAVIS_SCENARIO_CSV when set.
TEST(ShippedScenarios, WriteTheirTrajectoriesForTheFigure) {
  std::string csv = "scenario,scene,kind,name,t_s,x,y,z\n";
  int rows = 0;
  for (const std::string& name : kShipped) {
    const Scenario s = LoadScenarioYaml(ShippedPath(name));
    const std::string scene =
        s.scene.file.empty() ? s.scene.generator : s.scene.file.stem().string();
    const double duration_s = ToSeconds(s.duration_ns);
    for (const VehicleOptions& v : s.world.vehicles) {
      const auto add = [&](double t, const Eigen::Vector3d& p) {
        csv += fmt::format("{},{},vehicle,{},{:.2f},{:.4f},{:.4f},{:.4f}\n", name, scene, v.name, t,
                           p.x(), p.y(), p.z());
        ++rows;
      };
      if (!v.reference) {
        add(0.0, v.kind == VehicleKind::kGroundRobot
                     ? Eigen::Vector3d(v.ground_robot_options.x_m, v.ground_robot_options.y_m, 0)
                     : v.quadrotor_options.T_world_body_initial.translation());
        continue;
      }
      for (double t = 0.0; t <= duration_s + 1e-9; t += 0.1) {
        add(t, v.reference->Evaluate(t).p_world);
      }
    }
    for (const TargetOptions& target : s.world.targets) {
      const MovingTarget motion(target.motion);
      for (double t = 0.0; t <= duration_s + 1e-9; t += 0.1) {
        const Eigen::Vector3d p = motion.PoseAt(FromSeconds(t)).translation();
        csv += fmt::format("{},{},target,{},{:.2f},{:.4f},{:.4f},{:.4f}\n", name, scene,
                           target.name, t, p.x(), p.y(), p.z());
      }
    }
  }
  EXPECT_GT(rows, 500);
  WriteTestFile("scenario_trajectories.csv", csv);
  if (const char* out = std::getenv("MAVIS_SCENARIO_CSV")) std::ofstream(out) << csv;
}

}  // namespace
}  // namespace mavis::sim
