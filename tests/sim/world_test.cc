// The closed-loop World: delivery order and timing of every sensor, latencies, commands and
// their latency, kinematic vehicles, ground contact and sonar against the scene, moving meshes,
// camera frames against direct renders, motion blur, determinism and option errors.

#include "mavis/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "mavis/base/errors.h"
#include "mavis/sim/flatness.h"
#include "mavis/sim/trajectory_generators.h"
#include "test_support.h"
#include "world_test_util.h"

namespace mavis::sim {
namespace {

using ::mavis::testing::MatrixNear;
using ::mavis::testing::PoseNear;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using namespace ::mavis::sim::world_testing;

// A quadrotor in the air with every non-camera sensor, and a world start that is not 0.
WorldOptions SensorTimingWorld(Timestamp start_ns) {
  VehicleOptions v = AirborneQuadrotor({0.0, 0.0, 1.0});
  v.sensors.imu = ImuModelOptions{.rate_hz = 200.0};
  v.sensors.sonar = RangeSensorOptions{.rate_hz = 25.0, .latency_s = 0.010};
  v.sensors.altimeter = AltimeterOptions{.rate_hz = 50.0, .latency_s = 0.0021};
  v.sensors.navdata = NavdataModelOptions{.rate_hz = 15.0, .latency_s = 0.1};
  v.sensors.ground_truth = GroundTruthOptions{.rate_hz = 100.0};
  WorldOptions options = NoImages({v});
  options.start_ns = start_ns;
  return options;
}

TEST(World, DeliversEverySensorOnItsClockInArrivalOrder) {
  const Timestamp start = 3 * kS;
  World world(StepScene(), SensorTimingWorld(start));
  EXPECT_EQ(world.time_ns(), start);
  EXPECT_THAT(world.SensorNames(0),
              ::testing::ElementsAre("imu0", "sonar0", "altimeter0", "navdata0",
                                     "state_groundtruth_estimate0"));
  world.SendCommand(0, QuadrotorCommand{ToyDroneCommand{.pitch = 0.3, .yaw_rate = 0.2}});
  const std::vector<WorldMeasurement> stream = world.StepTo(start + kS);
  EXPECT_EQ(world.time_ns(), start + kS);

  struct Expected {
    std::string sensor;
    int index;
    Timestamp period_ns, latency_ns;
    std::size_t count;
  };
  // Counts: every t = start + k period with t + latency <= start + 1 s.
  const Expected expected[] = {{"imu0", 0, 5 * kMs, 0, 201},
                               {"sonar0", 1, 40 * kMs, 10 * kMs, 25},
                               {"altimeter0", 2, 20 * kMs, 2'100'000, 50},
                               {"navdata0", 3, 66'666'667, 100 * kMs, 14},
                               {"state_groundtruth_estimate0", 4, 10 * kMs, 0, 101}};
  for (const Expected& e : expected) {
    const auto samples = OfSensor(stream, e.sensor);
    ASSERT_EQ(samples.size(), e.count) << e.sensor;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const Timestamp t =
          start + (e.sensor == "navdata0" ? std::llround(static_cast<double>(k) * 1e9 / 15.0)
                                          : static_cast<Timestamp>(k) * e.period_ns);
      EXPECT_EQ(TimestampOf(samples[k].measurement), t) << e.sensor << " " << k;
      EXPECT_EQ(samples[k].arrival_ns, t + e.latency_ns) << e.sensor << " " << k;
      EXPECT_EQ(samples[k].sensor_index, e.index);
      EXPECT_EQ(samples[k].vehicle, 0);
    }
  }
  EXPECT_EQ(stream.size(), 201u + 25 + 50 + 14 + 101);
  for (std::size_t i = 1; i < stream.size(); ++i) {
    const auto& a = stream[i - 1];
    const auto& b = stream[i];
    const auto ka =
        std::make_tuple(a.arrival_ns, a.vehicle, a.sensor_index, TimestampOf(a.measurement));
    const auto kb =
        std::make_tuple(b.arrival_ns, b.vehicle, b.sensor_index, TimestampOf(b.measurement));
    EXPECT_LT(ka, kb) << "at " << i;
  }

  // The same world cut into uneven steps gives the same stream, bit for bit, each step
  // delivering exactly its arrivals in (previous end, end].
  World stepped(StepScene(), SensorTimingWorld(start));
  stepped.SendCommand(0, QuadrotorCommand{ToyDroneCommand{.pitch = 0.3, .yaw_rate = 0.2}});
  std::vector<WorldMeasurement> pieces;
  Timestamp previous = start - 1;
  for (const Timestamp dt : {Timestamp{0}, 3 * kMs, 17 * kMs, Timestamp{1}, 250 * kMs,
                             Timestamp{2'499'999}, 5 * kMs, 400 * kMs}) {
    std::vector<WorldMeasurement> step = stepped.Step(dt);
    for (const WorldMeasurement& m : step) {
      EXPECT_GT(m.arrival_ns, previous);
      EXPECT_LE(m.arrival_ns, stepped.time_ns());
    }
    previous = stepped.time_ns();
    Append(std::move(step), &pieces);
  }
  Append(stepped.StepTo(start + kS), &pieces);
  EXPECT_EQ(Bytes(pieces), Bytes(stream));
  EXPECT_EQ(Hex(stepped.VehicleState(0).T_world_body), Hex(world.VehicleState(0).T_world_body));
}

TEST(World, LatencyShiftsArrivalNotMeasurement) {
  const WorldOptions prompt = SensorTimingWorld(0);
  WorldOptions late = prompt;
  late.vehicles[0].sensors.imu->latency_s = 0.0033;
  late.vehicles[0].sensors.sonar->latency_s = 0.05;
  World a(StepScene(), prompt);
  World b(StepScene(), late);
  const auto stream_a = a.StepTo(kS);
  const auto stream_b = b.StepTo(kS);
  for (const std::string sensor : {"imu0", "sonar0"}) {
    const auto samples_a = OfSensor(stream_a, sensor);
    const auto samples_b = OfSensor(stream_b, sensor);
    const Timestamp latency = sensor == "imu0" ? 3'300'000 : 50 * kMs;
    // The late stream ends earlier (the last ones arrive after 1 s) but is the same data.
    ASSERT_EQ(samples_b.size(), sensor == "imu0" ? 200u : 24u);
    for (std::size_t k = 0; k < samples_b.size(); ++k) {
      EXPECT_EQ(samples_b[k].arrival_ns, TimestampOf(samples_b[k].measurement) + latency);
      EXPECT_EQ(Payload(samples_b[k]), Payload(samples_a[k]));
    }
  }
}

TEST(World, HoveringQuadrotorHoldsUnderVelocityCommand) {
  const Eigen::Vector3d p0(1.0, 2.0, 1.5);
  World world(StepScene(), NoImages({AirborneQuadrotor(p0, 0.3)}));
  world.SendCommand(0, QuadrotorCommand{VelocityCommand{}});
  world.StepTo(3 * kS);
  const KinematicState s = world.VehicleState(0);
  EXPECT_LT((s.T_world_body.translation() - p0).norm(), 1e-3);
  EXPECT_LT(s.v_world.norm(), 1e-3);
  EXPECT_NEAR(YawOf(s.T_world_body.rotation()), 0.3, 1e-3);
  ASSERT_NE(world.quadrotor(0), nullptr);
  EXPECT_EQ(world.ground_robot(0), nullptr);
  EXPECT_FALSE(world.quadrotor(0)->on_ground());
}

TEST(World, ToyDroneCommandMovesTheDocumentedWay) {
  struct Case {
    ToyDroneCommand command;
    Eigen::Vector3d direction;  // expected displacement direction, or zero for a yaw check
    double yaw_sign;
  };
  const Case cases[] = {{{.pitch = 0.5}, Eigen::Vector3d::UnitX(), 0.0},
                        {{.roll = 0.5}, -Eigen::Vector3d::UnitY(), 0.0},
                        {{.vertical_speed = 0.5}, Eigen::Vector3d::UnitZ(), 0.0},
                        {{.yaw_rate = 0.5}, Eigen::Vector3d::Zero(), 1.0}};
  for (const Case& c : cases) {
    const Eigen::Vector3d p0(0.0, 0.0, 1.5);
    World world(StepScene(), NoImages({AirborneQuadrotor(p0)}));
    world.SendCommand(0, QuadrotorCommand{c.command});
    world.StepTo(1500 * kMs);
    const KinematicState s = world.VehicleState(0);
    const Eigen::Vector3d d = s.T_world_body.translation() - p0;
    if (c.direction.norm() > 0.0) {
      EXPECT_GT(d.dot(c.direction), 0.2) << d.transpose();
      EXPECT_LT((d - d.dot(c.direction) * c.direction).norm(), 0.3 * d.norm()) << d.transpose();
    } else {
      EXPECT_GT(c.yaw_sign * YawOf(s.T_world_body.rotation()), 0.15);
      EXPECT_LT(d.norm(), 0.05);
    }
  }
}

TEST(World, CommandActsAfterTheVehiclesCommandLatency) {
  const VehicleOptions v = AirborneQuadrotor({0.0, 0.0, 1.0});
  ASSERT_NEAR(v.quadrotor.command_latency_s, 0.1, 1e-12);  // ArDrone2
  World idle(StepScene(), NoImages({v}));
  World commanded(StepScene(), NoImages({v}));
  idle.StepTo(500 * kMs);
  commanded.StepTo(500 * kMs);
  commanded.SendCommand(0, QuadrotorCommand{ToyDroneCommand{.vertical_speed = 1.0}});
  // Until the command reaches the autopilot (0.6 s) both flights are the same, bit for bit.
  idle.StepTo(600 * kMs);
  commanded.StepTo(600 * kMs);
  EXPECT_EQ(Hex(commanded.VehicleState(0).T_world_body), Hex(idle.VehicleState(0).T_world_body));
  EXPECT_EQ(Hex(commanded.VehicleState(0).v_world), Hex(idle.VehicleState(0).v_world));
  idle.StepTo(602 * kMs);
  commanded.StepTo(602 * kMs);
  EXPECT_NE(Hex(commanded.VehicleState(0).v_world), Hex(idle.VehicleState(0).v_world));
  idle.StepTo(800 * kMs);
  commanded.StepTo(800 * kMs);
  EXPECT_GT(commanded.VehicleState(0).v_world.z(), idle.VehicleState(0).v_world.z() + 0.1);
}

TEST(World, GroundRobotDrivesUnderUnicycleCommand) {
  VehicleOptions robot;
  robot.name = "create0";
  robot.kind = VehicleKind::kGroundRobot;
  robot.ground_robot_options.yaw_rad = std::numbers::pi / 2;
  World world(StepScene(), NoImages({robot}));
  world.SendCommand(0, UnicycleCommand{.v_mps = 0.3});
  world.StepTo(2 * kS);
  const Eigen::Vector3d p = world.VehicleState(0).T_world_body.translation();
  EXPECT_GT(p.y(), 0.45);  // 0.3 m/s after a 0.3 s ramp
  EXPECT_LT(p.y(), 0.6);
  EXPECT_NEAR(p.x(), 0.0, 1e-9);
  ASSERT_NE(world.ground_robot(0), nullptr);
}

TEST(World, KinematicGroundTruthIsTheReferenceState) {
  const auto circle = std::make_shared<CircleTrajectory>(
      CircleOptions{.radius_m = 1.0, .duration_s = 5.0, .ramp_s = 1.0});
  VehicleOptions v = Kinematic(circle);
  v.reference_start_ns = 200 * kMs;
  v.sensors.ground_truth = GroundTruthOptions{.rate_hz = 200.0};
  World world(StepScene(), NoImages({v}));
  const auto truth = world.StepTo(1500 * kMs);
  ASSERT_EQ(truth.size(), 301u);
  for (const WorldMeasurement& m : truth) {
    const auto& sample = std::get<GroundTruthSample>(m.measurement);
    const double t_s = std::max(0.0, ToSeconds(sample.t_ns - v.reference_start_ns));
    const KinematicState expected = StateFromTrajectory(*circle, t_s, sample.t_ns);
    EXPECT_THAT(sample.T_world_body, PoseNear(expected.T_world_body, 1e-14)) << sample.t_ns;
    EXPECT_THAT(sample.v_world_body, MatrixNear(expected.v_world, 1e-14)) << sample.t_ns;
  }
  // Held at the start before reference_start_ns.
  EXPECT_EQ(Hex(std::get<GroundTruthSample>(truth[0].measurement).T_world_body),
            Hex(std::get<GroundTruthSample>(truth[40].measurement).T_world_body));
  EXPECT_EQ(Hex(world.VehicleState(0).T_world_body),
            Hex(StateFromTrajectory(*circle, 1.3, 1500 * kMs).T_world_body));
  EXPECT_THAT([&] { world.SendCommand(0, QuadrotorCommand{VelocityCommand{}}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("'mav0' is a kinematic vehicle")));
}

TEST(World, SonarReadsTheFloorStepButNotItsOwnBody) {
  // 1.5 m above the floor, over the 0.5 m step for x in [1, 3], inside its own body mesh (and
  // clear of the unused target mesh at the origin).
  VehicleOptions v = Kinematic(std::make_shared<LineTrajectory>(
      Eigen::Vector3d(-1.0, 1.0, 1.5), Eigen::Vector3d(1.0, 0.0, 0.0), 5.0));
  v.mesh = "body";
  v.sensors.sonar = RangeSensorOptions{.rate_hz = 25.0, .noise_sigma_m = 0.0};
  v.sensors.navdata = NavdataModelOptions{.rate_hz = 25.0, .altitude_noise_sigma_m = 0.0};
  World world(StepScene(/*moving_meshes=*/true), NoImages({v}));
  const auto stream = world.StepTo(5 * kS);
  ASSERT_EQ(stream.size(), 2u * 126);
  int over_step = 0;
  for (const WorldMeasurement& m : stream) {
    double height = 0.0;
    if (const auto* range = std::get_if<RangeSample>(&m.measurement)) {
      ASSERT_TRUE(range->valid) << range->t_ns;
      height = range->range_m;
    } else {
      height = std::get<NavdataSample>(m.measurement).altitude_m;
    }
    const double x = -1.0 + ToSeconds(TimestampOf(m.measurement));
    if (x > 1.01 && x < 2.99) {
      EXPECT_NEAR(height, 1.0, 1e-5) << m.sensor << " at x = " << x;
      ++over_step;
    } else if (x < 0.99 || x > 3.01) {
      EXPECT_NEAR(height, 1.5, 1e-5) << m.sensor << " at x = " << x;
    }
  }
  EXPECT_EQ(over_step, 2 * 49);
}

TEST(World, QuadrotorStandsAndLandsOnTheSceneNotOnItsBody) {
  // Placed above the step top: stands on it, although its hull's bottom touches the step (a
  // floor ray that skipped the hull by restarting behind it would miss the step).
  VehicleOptions on_step;
  on_step.name = "on_step";
  on_step.quadrotor_options.T_world_body_initial = SE3d(SO3d(), Eigen::Vector3d(2.0, 0.0, 0.6));
  on_step.mesh = "body";
  on_step.T_body_mesh = SE3d(SO3d(), Eigen::Vector3d(0.0, 0.0, 0.05));
  VehicleOptions beside;  // default start: on the floor
  beside.name = "beside";
  beside.quadrotor_options.T_world_body_initial = SE3d(SO3d(), Eigen::Vector3d(-2.0, 0.0, 0.0));
  VehicleOptions landing = AirborneQuadrotor({1.5, 1.0, 1.2});
  landing.name = "landing";
  World world(StepScene(/*moving_meshes=*/true), NoImages({on_step, beside, landing}));
  EXPECT_NEAR(world.VehicleState(0).T_world_body.translation().z(), 0.5, 1e-12);
  EXPECT_NEAR(world.VehicleState(1).T_world_body.translation().z(), 0.0, 1e-12);
  world.SendCommand(2, QuadrotorCommand{VelocityCommand{.v_heading = {0.0, 0.0, -0.5}}});
  world.StepTo(3 * kS);
  EXPECT_NEAR(world.VehicleState(0).T_world_body.translation().z(), 0.5, 1e-12);
  EXPECT_TRUE(world.quadrotor(0)->on_ground());
  const Eigen::Vector3d p = world.VehicleState(2).T_world_body.translation();
  EXPECT_TRUE(world.quadrotor(2)->on_ground()) << p.transpose();
  EXPECT_NEAR(p.z(), 0.5, 1e-12);
  EXPECT_NEAR(p.x(), 1.5, 1e-3);
  EXPECT_EQ(world.VehicleIndex("landing"), 2);
  EXPECT_THAT([&] { world.VehicleIndex("mav9"); },
              ThrowsMessage<InvalidOptions>(HasSubstr("on_step, beside, landing")));
}

TEST(World, MovingMeshesFollowTargetsAndVehiclesAndRaysSeeThem) {
  TargetOptions target;
  target.motion = MovingTargetOptions{.center = {0.0, -4.0}, .radius_m = 2.0, .speed_mps = 0.5};
  const Eigen::Vector3d target_start = MovingTarget(target.motion).PoseAt(0).translation();
  // Hovering 3 m above the target's start point (and so, first, above the target).
  VehicleOptions v = Kinematic(Hover(target_start + Eigen::Vector3d(0.0, 0.0, 3.0)));
  v.mesh = "body";
  v.T_body_mesh = SE3d(SO3d::RotZ(0.5), Eigen::Vector3d(0.0, 0.0, 0.1));
  v.sensors.sonar = RangeSensorOptions{.rate_hz = 25.0, .noise_sigma_m = 0.0};
  WorldOptions options = NoImages({v});
  options.targets = {target};
  World world(StepScene(/*moving_meshes=*/true), options);
  ASSERT_EQ(world.num_targets(), 1);
  const auto stream = world.StepTo(2 * kS);
  ASSERT_EQ(stream.size(), 51u);
  EXPECT_NEAR(std::get<RangeSample>(stream.front().measurement).range_m, 2.4, 1e-5);
  EXPECT_NEAR(std::get<RangeSample>(stream.back().measurement).range_m, 3.0, 1e-5);

  // The scene holds the poses of the last sample (2 s).
  const Scene& scene = world.scene();
  const SE3d T_world_target = world.TargetPose(0, 2 * kS);
  EXPECT_GT((T_world_target.translation() - target_start).norm(), 0.9);
  EXPECT_EQ(Hex(scene.meshes[2].T_world_mesh), Hex(T_world_target));
  EXPECT_EQ(Hex(scene.meshes[3].T_world_mesh),
            Hex(world.VehicleState(0).T_world_body * v.T_body_mesh));
  const auto hit = world.ray_caster().Cast(T_world_target.translation() + Eigen::Vector3d(0, 0, 2),
                                           -Eigen::Vector3d::UnitZ(), 10.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->mesh_index, 2);
  EXPECT_NEAR(hit->point_world.z(), 0.6, 1e-5);
  EXPECT_NEAR(world.TargetVelocity(0, 2 * kS).norm(), 0.5, 1e-6);
}

TEST(World, CameraFrameOfKinematicVehicleEqualsDirectRender) {
  const Scene scene = StepScene();
  std::string error;
  auto renderer = TryRenderer(scene, &error);
  if (!renderer) GTEST_SKIP() << "no OpenGL rendering on this machine: " << error;
  const auto circle = std::make_shared<CircleTrajectory>(
      CircleOptions{.center_world = {1.0, 0.0, 1.5}, .radius_m = 1.0, .duration_s = 5.0});
  VehicleOptions v = Kinematic(circle);
  CameraMount mount = DownMount();
  mount.outputs.depth = true;
  v.sensors.cameras = {mount};
  WorldOptions options;
  options.vehicles = {v};
  World world(scene, options);
  EXPECT_THAT(world.SensorNames(0), ::testing::ElementsAre("cam0"));
  const auto frames = world.StepTo(300 * kMs);
  ASSERT_EQ(frames.size(), 7u);
  const WorldMeasurement& m = frames[3];
  const auto& frame = std::get<ImageFrame>(m.measurement);
  ASSERT_EQ(frame.t_ns, 150 * kMs);
  EXPECT_EQ(m.arrival_ns, 150 * kMs);
  ASSERT_EQ(frame.image.type(), CV_8UC1);
  ASSERT_EQ(m.depth.type(), CV_32FC1);

  CameraRenderer direct(renderer.get(), mount.camera, mount.render);
  const SE3d T_world_cam =
      StateFromTrajectory(*circle, 0.15, frame.t_ns).T_world_body * DownCamera();
  const RenderedFrame expected = direct.Render(T_world_cam, frame.t_ns, mount.outputs);
  EXPECT_TRUE(Identical(frame.image, expected.grey));
  EXPECT_TRUE(Identical(m.depth, expected.depth));
  cv::Scalar mean, stddev;
  cv::meanStdDev(frame.image, mean, stddev);
  EXPECT_GT(stddev[0], 5.0);  // textured: a wrong pose would show
  // The floor at the centre pixel lies 1.5 m below (or 1.0 m over the step).
  const float centre = m.depth.at<float>(60, 80);
  EXPECT_TRUE(std::abs(centre - 1.5f) < 1e-3f || std::abs(centre - 1.0f) < 1e-3f) << centre;
  // A different instant is a different image.
  EXPECT_FALSE(Identical(std::get<ImageFrame>(frames[4].measurement).image, expected.grey));
}

TEST(World, MotionBlurNeedsItsWindowAndDiffersFromTheSharpFrame) {
  const Scene scene = StepScene();
  // Half the exposure (and readout) longer than the latency: rejected before any rendering.
  {
    VehicleOptions v = Kinematic(Hover({0.0, 0.0, 1.0}));
    CameraMount mount = DownMount();
    mount.render.exposure_time_s = 0.02;
    mount.latency_s = 0.009;
    v.sensors.cameras = {mount};
    EXPECT_THAT([&] { World(scene, NoImages({v})); },
                ThrowsMessage<InvalidOptions>(
                    AllOf(HasSubstr("vehicle 'mav0': camera 'cam0'"), HasSubstr("latency_s"))));
    mount.render.exposure_time_s = 0.0;
    mount.render.line_delay_s = 1e-4;  // readout 11.9 ms: w = 5.95 ms
    mount.latency_s = 0.005;
    v.sensors.cameras = {mount};
    EXPECT_THAT([&] { World(scene, NoImages({v})); },
                ThrowsMessage<InvalidOptions>(HasSubstr("0.00595")));
  }
  std::string error;
  auto renderer = TryRenderer(scene, &error);
  if (!renderer) GTEST_SKIP() << "no OpenGL rendering on this machine: " << error;
  const auto circle = std::make_shared<CircleTrajectory>(CircleOptions{
      .center_world = {0.0, 0.0, 1.0}, .radius_m = 1.0, .speed_mps = 2.0, .ramp_s = 0.0});
  VehicleOptions v = Kinematic(circle);
  CameraMount sharp = DownMount("cam0");
  CameraMount blurred = DownMount("cam1");
  blurred.render.exposure_time_s = 0.02;
  blurred.render.motion_blur_samples = 5;
  blurred.latency_s = 0.01;  // exactly w: accepted
  v.sensors.cameras = {sharp, blurred};
  // A quadrotor flying fast with a blurred, rolling-shutter camera, rendered from its history.
  VehicleOptions quad = AirborneQuadrotor({-2.0, 0.0, 1.0});
  quad.name = "mav1";
  CameraMount quad_cam = DownMount("cam0");
  quad_cam.render.exposure_time_s = 0.02;
  quad_cam.render.motion_blur_samples = 4;
  quad_cam.render.line_delay_s = 5e-5;
  quad_cam.latency_s = 0.02;
  quad.sensors.cameras = {quad_cam};
  WorldOptions options;
  options.vehicles = {v, quad};
  World world(scene, options);
  world.SendCommand(1, QuadrotorCommand{ToyDroneCommand{.pitch = 1.0}});
  const auto stream = world.StepTo(500 * kMs);
  std::vector<WorldMeasurement> frames0, quad_frames;
  for (const auto& m : OfSensor(stream, "cam0"))
    (m.vehicle == 0 ? frames0 : quad_frames).push_back(m);
  const auto frames1 = OfSensor(stream, "cam1");
  ASSERT_EQ(frames1.size(), 10u);  // t <= 490 ms
  for (const WorldMeasurement& m : frames1) {
    EXPECT_EQ(m.arrival_ns, TimestampOf(m.measurement) + 10 * kMs);
  }
  const auto& sharp_frame = std::get<ImageFrame>(frames0[4].measurement);
  const auto& blurred_frame = std::get<ImageFrame>(frames1[4].measurement);
  ASSERT_EQ(sharp_frame.t_ns, 200 * kMs);
  ASSERT_EQ(blurred_frame.t_ns, 200 * kMs);
  EXPECT_GT(MeanAbsDifference(sharp_frame.image, blurred_frame.image), 1.0);
  EXPECT_LT(MeanAbsDifference(sharp_frame.image, blurred_frame.image), 40.0);
  // The blurred frame is the renderer's own motion blur along the exact reference motion.
  CameraRenderer direct(renderer.get(), blurred.camera, blurred.render);
  const RenderedFrame expected = direct.Render(
      [&](Timestamp t) {
        return StateFromTrajectory(*circle, ToSeconds(t), t).T_world_body * DownCamera();
      },
      blurred_frame.t_ns, blurred.outputs);
  EXPECT_TRUE(Identical(blurred_frame.image, expected.grey));

  // The quadrotor's frames: one per 50 ms, t + 20 ms <= 500 ms.
  ASSERT_EQ(quad_frames.size(), 10u);
  cv::Scalar mean, stddev;
  cv::meanStdDev(std::get<ImageFrame>(quad_frames.back().measurement).image, mean, stddev);
  EXPECT_GT(stddev[0], 2.0);
}

// Two worlds, same inputs (quadrotor with every noisy sensor, a moving target, a body mesh,
// commands, and a blurred camera when OpenGL is there): identical streams.
std::string RunDeterminismWorld(bool images) {
  TargetOptions target;
  target.motion = MovingTargetOptions{.center = {0.0, 0.0}, .radius_m = 1.0, .speed_mps = 0.7};
  VehicleOptions v = AirborneQuadrotor({0.5, -0.5, 1.2}, 0.2);
  v.mesh = "body";
  v.T_body_mesh = SE3d(SO3d(), Eigen::Vector3d(0.0, 0.0, 0.15));
  v.sensors.imu = ImuModelOptions{.rate_hz = 200.0, .seed = 11};
  v.sensors.sonar = RangeSensorOptions{.rate_hz = 25.0, .seed = 12, .dropout_probability = 0.1};
  v.sensors.altimeter = AltimeterOptions{.rate_hz = 50.0, .seed = 13};
  v.sensors.navdata = NavdataModelOptions{.rate_hz = 200.0, .seed = 14};
  v.sensors.ground_truth = GroundTruthOptions{};
  CameraMount mount = DownMount();
  mount.render.exposure_time_s = 0.01;
  mount.render.motion_blur_samples = 3;
  mount.render.sensor.read_noise_sigma_dn = 2.0;
  mount.latency_s = 0.03;
  v.sensors.cameras = {mount};
  WorldOptions options;
  options.render_images = images;
  options.vehicles = {v};
  options.targets = {target};
  World world(StepScene(/*moving_meshes=*/true), options);
  std::vector<WorldMeasurement> stream;
  for (int k = 0; k < 12; ++k) {
    world.SendCommand(0, QuadrotorCommand{ToyDroneCommand{
                             .roll = 0.1 * (k % 3 - 1), .pitch = 0.3, .yaw_rate = 0.2}});
    Append(world.Step(37 * kMs), &stream);
  }
  return Bytes(stream);
}

TEST(World, SameInputsGiveIdenticalStreams) {
  std::string error;
  const bool images = TryRenderer(StepScene(), &error) != nullptr;
  const std::string a = RunDeterminismWorld(images);
  const std::string b = RunDeterminismWorld(images);
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b);
  if (!images) GTEST_SKIP() << "checked without camera images (no OpenGL: " << error << ")";
}

TEST(World, RejectsBadOptionsNamingTheCulprit) {
  const Scene scene = StepScene(/*moving_meshes=*/true);
  auto throws = [&](const WorldOptions& options, const std::string& message) {
    EXPECT_THAT([&] { World(scene, options); }, ThrowsMessage<InvalidOptions>(HasSubstr(message)))
        << message;
  };
  VehicleOptions quad = AirborneQuadrotor({0.0, 0.0, 1.0});
  {
    VehicleOptions v = quad;
    v.mesh = "drone_hull";
    throws(NoImages({v}), "vehicle 'mav0': mesh 'drone_hull' is not in scene 'step_scene'");
    v.mesh = "step";
    throws(NoImages({v}), "mesh 'step' of scene 'step_scene' is not marked moving");
    Scene twice = StepScene(/*moving_meshes=*/true);
    twice.meshes.push_back(twice.meshes.back());
    v.mesh = twice.meshes.back().name;
    EXPECT_THAT([&] { World(twice, NoImages({v})); },
                ThrowsMessage<InvalidOptions>(HasSubstr("has 2 meshes named 'body'")));
  }
  {
    WorldOptions options = NoImages({quad});
    TargetOptions target;
    target.name = "car";
    target.mesh = "floor";
    options.targets = {target};
    throws(options, "target 'car': mesh 'floor' of scene 'step_scene' is not marked moving");
    target.mesh = "target";
    VehicleOptions v = quad;
    v.mesh = "target";
    options.targets = {target};
    options.vehicles = {v};
    throws(options, "mesh 'target' is used by both target 'car' and vehicle 'mav0'");
  }
  throws(NoImages({quad, quad}), "two vehicles are named 'mav0'");
  {
    VehicleOptions v = quad;
    CameraMount mount = DownMount("imu0");
    v.sensors.cameras = {mount};
    v.sensors.imu = ImuModelOptions{};
    throws(NoImages({v}), "camera name 'imu0' is taken by the vehicle's IMU");
    v.sensors.cameras = {DownMount(), DownMount()};
    throws(NoImages({v}), "two cameras are named 'cam0'");
    v.sensors.cameras = {DownMount()};
    v.sensors.cameras[0].camera = nullptr;
    throws(NoImages({v}), "camera 'cam0': no camera model");
    v.sensors.cameras = {};
    v.sensors.imu->rate_hz = 0.0;
    throws(NoImages({v}), "vehicle 'mav0': imu0: invalid option: rate_hz = 0");
  }
  {
    VehicleOptions v;
    v.name = "ghost";
    v.kind = VehicleKind::kKinematic;
    throws(NoImages({v}), "vehicle 'ghost': a kinematic vehicle needs a reference trajectory");
  }
  World world(scene, NoImages({quad}));
  EXPECT_THAT([&] { world.SendCommand(0, UnicycleCommand{.v_mps = 1.0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("'mav0' is a quadrotor")));
  VehicleOptions robot;
  robot.name = "create0";
  robot.kind = VehicleKind::kGroundRobot;
  World robots(scene, NoImages({robot}));
  EXPECT_THAT([&] { robots.SendCommand(0, QuadrotorCommand{VelocityCommand{}}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("'create0' is a ground robot")));
}

// Not a test: writes the data of docs/figures/sim_world.png (tests/sim/plot_sim_world.py) to
// $MAVIS_FIGURE_DATA_DIR. Run with
//   sim_world_test --gtest_also_run_disabled_tests --gtest_filter=World.DISABLED_WriteFigureData
TEST(World, DISABLED_WriteFigureData) {
  const char* dir_env = std::getenv("MAVIS_FIGURE_DATA_DIR");
  const std::filesystem::path dir = dir_env ? dir_env : mavis::testing::TestTempDir();
  std::filesystem::create_directories(dir);
  std::string error;
  const bool images = TryRenderer(StepScene(), &error) != nullptr;

  // A closed loop: a quadrotor flies the corners of a 2 m square, half over the step, with one
  // VelocityCommand per 40 ms step computed from the ground truth of that step; the AR.Drone 2
  // preset's link adds 100 ms.
  VehicleOptions v = AirborneQuadrotor({0.0, -1.0, 1.2});
  v.sensors.imu = ImuModelOptions{.rate_hz = 200.0};
  v.sensors.sonar = RangeSensorOptions{.rate_hz = 25.0, .latency_s = 0.015};
  v.sensors.ground_truth = GroundTruthOptions{.rate_hz = 100.0};
  CameraMount mount = DownMount();
  mount.rate_hz = 20.0;
  mount.render.exposure_time_s = 0.01;
  mount.render.motion_blur_samples = 3;
  mount.latency_s = 0.035;
  v.sensors.cameras = {mount};
  WorldOptions options;
  options.render_images = images;
  options.vehicles = {v};
  World world(StepScene(), options);
  const std::vector<Eigen::Vector2d> corners = {{2, -1}, {2, 1}, {0, 1}, {0, -1}};
  std::ofstream arrivals(dir / "sim_world_arrivals.csv");
  std::ofstream flight(dir / "sim_world_flight.csv");
  arrivals << "sensor,t_ns,arrival_ns,window_ns\n";
  flight << "t_ns,x,y,z\n";
  std::size_t corner = 0;
  Eigen::Vector3d p_seen(0.0, -1.0, 1.2);
  while (world.time_ns() < 16 * kS) {
    for (const WorldMeasurement& m : world.Step(40 * kMs)) {
      const Timestamp t = TimestampOf(m.measurement);
      if (t < 300 * kMs) {
        const Timestamp window = m.sensor == "cam0" ? mount.window_ns() : 0;
        arrivals << fmt::format("{},{},{},{}\n", m.sensor, t, m.arrival_ns, window);
      }
      if (const auto* truth = std::get_if<GroundTruthSample>(&m.measurement)) {
        p_seen = truth->T_world_body.translation();
        flight << fmt::format("{},{:.5f},{:.5f},{:.5f}\n", t, p_seen.x(), p_seen.y(), p_seen.z());
      }
    }
    const Eigen::Vector2d error_xy = corners[corner] - p_seen.head<2>();
    if (error_xy.norm() < 0.1) corner = (corner + 1) % corners.size();
    const Eigen::Vector2d v_xy = 1.2 * error_xy.normalized() * std::min(1.0, error_xy.norm());
    const double yaw = YawOf(world.VehicleState(0).T_world_body.rotation());
    const Eigen::Vector2d v_heading = Eigen::Rotation2Dd(-yaw) * v_xy;
    world.SendCommand(0, QuadrotorCommand{VelocityCommand{
                             .v_heading = {v_heading.x(), v_heading.y(), 1.2 - p_seen.z()}}});
  }
}

}  // namespace
}  // namespace mavis::sim
