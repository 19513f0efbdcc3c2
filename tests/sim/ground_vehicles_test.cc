#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/sim/ground_robot.h"
#include "mavis/sim/imu_model.h"
#include "mavis/sim/moving_target.h"
#include "test_support.h"

namespace mavis::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr Timestamp kMs = 1'000'000;
constexpr Timestamp kSecond = 1'000'000'000;

TEST(GroundRobot, AcceleratesAtItsLimitUpToTheCreateTopSpeed) {
  GroundRobot robot;
  robot.SendCommand(0, {.v_mps = 2.0});  // clamped to 0.5 m/s
  robot.AdvanceTo(250 * kMs);
  EXPECT_NEAR(robot.v_mps(), 0.25, 1e-12);  // 1 m/s^2
  robot.AdvanceTo(2 * kSecond);
  EXPECT_NEAR(robot.v_mps(), 0.5, 1e-12);
  // 0.5 s of acceleration (0.125 m), then 1.5 s at 0.5 m/s.
  EXPECT_NEAR(robot.T_world_body().translation().x(), 0.125 + 0.75, 1e-9);
}

TEST(GroundRobot, WheelLimitKeepsTheCurvature) {
  GroundRobot robot;
  robot.SendCommand(0, {.v_mps = 0.5, .omega_rad_s = 3.0});
  robot.AdvanceTo(3 * kSecond);
  const double wheel = std::abs(robot.v_mps()) + 0.5 * 0.258 * std::abs(robot.omega_rad_s());
  EXPECT_NEAR(wheel, 0.5, 1e-9);
  EXPECT_NEAR(robot.omega_rad_s() / robot.v_mps(), 3.0 / 0.5, 1e-9);
}

TEST(GroundRobot, DrivesACircleWithCentripetalAcceleration) {
  GroundRobotOptions o;
  o.x_m = 1.0;
  o.yaw_rad = std::numbers::pi / 2;  // tangent to the unit circle around the origin
  GroundRobotParams p = IRobotCreate();
  p.max_linear_accel_mps2 = 1e3;  // reach the speed in one step: stay on the circle
  p.max_angular_accel_rad_s2 = 1e3;
  GroundRobot robot(p, o);
  robot.SendCommand(0, {.v_mps = 0.3, .omega_rad_s = 0.3});
  robot.AdvanceTo(5 * kMs);
  const double r0 = robot.T_world_body().translation().head<2>().norm();
  for (Timestamp t = 0; t < 30 * kSecond; t += 777 * kMs) {
    robot.AdvanceTo(robot.time_ns() + 777 * kMs);
    EXPECT_NEAR(robot.T_world_body().translation().head<2>().norm(), r0, 1e-9);
  }
  const KinematicState k = robot.kinematics();
  const Eigen::Vector3d inward = -k.T_world_body.translation().normalized();
  EXPECT_NEAR(k.a_world.dot(inward), 0.3 * 0.3 / 1.0, 1e-3);
  // An IMU on the robot feels the centripetal acceleration and gravity.
  const ImuModel imu({.noise_enabled = false});
  EXPECT_NEAR(imu.Ideal(k).accel_body.y(), 0.09, 1e-3);
  EXPECT_NEAR(imu.Ideal(k).accel_body.z(), kStandardGravity, 1e-12);
}

TEST(MovingTarget, GoesRoundACircleAtConstantSpeed) {
  MovingTargetOptions o;
  o.radius_m = 2.0;
  o.speed_mps = 0.5;
  o.start_ns = kSecond;
  const MovingTarget target(o);
  EXPECT_NEAR(target.path_length_m(), 2.0 * std::numbers::pi * 2.0, 1e-5);
  EXPECT_EQ(target.PoseAt(0).translation(), target.PoseAt(kSecond).translation());  // waits
  const double period_s = target.path_length_m() / 0.5;
  const Timestamp period = FromSeconds(period_s);
  EXPECT_LT((target.PoseAt(kSecond + period).translation() - Eigen::Vector3d(2, 0, 0)).norm(),
            1e-6);
  for (double t = 1.5; t < 20.0; t += 0.9) {
    const SE3d a = target.PoseAt(FromSeconds(t));
    const SE3d b = target.PoseAt(FromSeconds(t + 0.01));
    EXPECT_NEAR((b.translation() - a.translation()).norm(), 0.005, 1e-6);
    EXPECT_NEAR(a.translation().norm(), 2.0, 1e-5);
    // x axis along the motion, counter-clockwise.
    const Eigen::Vector3d x_axis = a.rotation() * Eigen::Vector3d::UnitX();
    EXPECT_GT(x_axis.dot((b.translation() - a.translation()).normalized()), 0.9999);
  }
}

TEST(MovingTarget, FollowsAClosedPolygon) {
  MovingTargetOptions o;
  o.path = TargetPath::kWaypoints;
  o.waypoints = {{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  o.speed_mps = 1.0;
  o.height_m = 0.4;
  const MovingTarget target(o);
  EXPECT_DOUBLE_EQ(target.path_length_m(), 6.0);
  EXPECT_THAT(target.PoseAt(FromSeconds(2.5)).translation(),
              mavis::testing::MatrixNear(Eigen::Vector3d(2, 0.5, 0.4), 1e-12));
  EXPECT_THAT(target.VelocityAt(FromSeconds(2.5)),
              mavis::testing::MatrixNear(Eigen::Vector3d(0, 1, 0), 1e-12));
  EXPECT_THAT(target.PoseAt(FromSeconds(6.5)).translation(),
              mavis::testing::MatrixNear(Eigen::Vector3d(0.5, 0, 0.4), 1e-12));
  o.waypoints.resize(2);
  EXPECT_THAT([&] { MovingTarget{o}; },
              ThrowsMessage<InvalidOptions>(HasSubstr("num_waypoints = 2")));
}

}  // namespace
}  // namespace mavis::sim
