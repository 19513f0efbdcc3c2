// CascadedPositionController: sign conventions, limits, bad inputs, and closed loops on the
// point-mass model of point_mass_model.h.

#include "mavis/control/cascaded_position_controller.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "mavis/base/errors.h"
#include "point_mass_model.h"
#include "test_support.h"

namespace mavis::control {
namespace {

using ::mavis::testing::MatrixNear;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr Timestamp kMs = 1'000'000;

Eigen::Matrix3d FromEuler(const AttitudeThrustSetpoint& c) {
  return (Eigen::AngleAxisd(c.yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(c.pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(c.roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

VehicleState At(const Eigen::Vector3d& p, Timestamp t_ns = 0) {
  VehicleState s;
  s.t_ns = t_ns;
  s.p_world = p;
  return s;
}

PositionReference To(const Eigen::Vector3d& p, double yaw = 0.0) {
  PositionReference r;
  r.p_world = p;
  r.yaw_rad = yaw;
  return r;
}

TEST(CascadedPositionController, HoversLevelAtTheSetPoint) {
  CascadedPositionController c;
  const ControlOutput out = c.Update(At({1.0, 2.0, 1.0}), To({1.0, 2.0, 1.0}, 0.4));
  EXPECT_EQ(out.status, ControlStatus::kOk);
  EXPECT_NEAR(out.command.roll_rad, 0.0, 1e-12);
  EXPECT_NEAR(out.command.pitch_rad, 0.0, 1e-12);
  EXPECT_NEAR(out.command.yaw_rad, 0.4, 1e-12);
  EXPECT_FALSE(out.command.yaw_is_rate);
  EXPECT_NEAR(out.command.thrust_n, 0.05 * kStandardGravity, 1e-12);
}

TEST(CascadedPositionController, SignsFollowTheBodyFrameConventions) {
  {
    CascadedPositionController c;  // target ahead (+x): nose down, pitch > 0
    const ControlOutput out = c.Update(At({0, 0, 1}), To({1, 0, 1}));
    EXPECT_GT(out.command.pitch_rad, 0.05);
    EXPECT_NEAR(out.command.roll_rad, 0.0, 1e-12);
  }
  {
    CascadedPositionController c;  // target to the left (+y): bank left, roll < 0
    const ControlOutput out = c.Update(At({0, 0, 1}), To({0, 1, 1}));
    EXPECT_LT(out.command.roll_rad, -0.05);
    EXPECT_NEAR(out.command.pitch_rad, 0.0, 1e-12);
  }
  {
    CascadedPositionController c;  // yawed 90 deg: world +y is ahead
    const ControlOutput out = c.Update(At({0, 0, 1}), To({0, 1, 1}, std::numbers::pi / 2));
    EXPECT_GT(out.command.pitch_rad, 0.05);
    EXPECT_NEAR(out.command.roll_rad, 0.0, 1e-12);
  }
  {
    CascadedPositionController c;  // target above: more thrust
    EXPECT_GT(c.Update(At({0, 0, 1}), To({0, 0, 2})).command.thrust_n, 0.05 * kStandardGravity);
  }
}

TEST(CascadedPositionController, AttitudePointsTheBodyZAxisAlongTheForce) {
  CascadedPositionControllerOptions o;
  o.thrust_along_current_body_z = false;
  for (double yaw : {0.0, 0.7, -2.5}) {
    CascadedPositionController c(o);
    const ControlOutput out = c.Update(At({0, 0, 1}), To({0.3, -0.2, 1.1}, yaw));
    const Eigen::Vector3d z_body = FromEuler(out.command).col(2);
    EXPECT_THAT(z_body, MatrixNear(out.force_world.normalized(), 1e-12)) << yaw;
    EXPECT_NEAR(out.command.thrust_n, out.force_world.norm(), 1e-12);
  }
}

TEST(CascadedPositionController, RespectsTiltAndSpeedLimitsFarFromTheTarget) {
  CascadedPositionController c;
  const double max_tilt = c.options().max_tilt_rad;
  for (int k = 0; k < 50; ++k) {
    const ControlOutput out =
        c.Update(At({0, 0, 1}, k * 20 * kMs), To({30.0, -40.0, 1.0}));  // 50 m away
    const double tilt = std::acos(FromEuler(out.command)(2, 2));
    EXPECT_LE(tilt, max_tilt + 1e-9);
    EXPECT_LE(out.v_setpoint_world.head<2>().norm(), c.options().max_speed_xy_mps + 1e-12);
    EXPECT_TRUE(out.speed_limited);
  }
  EXPECT_TRUE(c.Update(At({0, 0, 1}, 2000 * kMs), To({30.0, -40.0, 1.0})).tilt_limited);
  // Climb and descent rates too.
  EXPECT_NEAR(c.Update(At({0, 0, 1}, 2100 * kMs), To({0, 0, 50})).v_setpoint_world.z(), 0.8, 1e-12);
  EXPECT_NEAR(c.Update(At({0, 0, 1}, 2200 * kMs), To({0, 0, -50})).v_setpoint_world.z(), -0.6,
              1e-12);
}

TEST(CascadedPositionController, YawRateModeIsClampedAndKeepsTheCurrentYaw) {
  CascadedPositionController c;
  VehicleState s = At({0, 0, 1});
  s.R_world_body = SO3d::RotZ(0.5);
  PositionReference r = To({0, 0, 1});
  r.yaw_is_rate = true;
  r.yaw_rate_rad_s = 10.0;
  const ControlOutput out = c.Update(s, r);
  EXPECT_TRUE(out.command.yaw_is_rate);
  EXPECT_EQ(out.command.yaw_rate_rad_s, 2.0);
  EXPECT_NEAR(out.command.yaw_rad, 0.5, 1e-12);
}

TEST(CascadedPositionController, BadStateOrTimeHoldsTheLastCommand) {
  CascadedPositionController c;
  const ControlOutput first = c.Update(At({0, 0, 1}, 100 * kMs), To({1, 0, 1}));
  ControlOutput out = c.Update(At({kNaN, 0, 1}, 120 * kMs), To({1, 0, 1}));
  EXPECT_EQ(out.status, ControlStatus::kInvalidState);
  EXPECT_EQ(out.command.pitch_rad, first.command.pitch_rad);
  EXPECT_EQ(out.command.thrust_n, first.command.thrust_n);
  out = c.Update(At({0, 0, 1}, 120 * kMs), To({1, kNaN, 1}));
  EXPECT_EQ(out.status, ControlStatus::kInvalidState);
  out = c.Update(At({0, 0, 1}, 100 * kMs), To({1, 0, 1}));
  EXPECT_EQ(out.status, ControlStatus::kInvalidTime);
  EXPECT_THAT(out.reason, HasSubstr("not after"));
  EXPECT_EQ(out.command.pitch_rad, first.command.pitch_rad);
  // Before any valid step: level at hover thrust.
  CascadedPositionController fresh;
  out = fresh.Update(At({kNaN, 0, 1}), To({1, 0, 1}));
  EXPECT_EQ(out.command.roll_rad, 0.0);
  EXPECT_NEAR(out.command.thrust_n, fresh.HoverThrust(), 1e-12);
}

TEST(CascadedPositionController, OptionsCheckNamesTheField) {
  CascadedPositionControllerOptions o;
  o.mass_kg = 0.0;
  EXPECT_THAT([&] { CascadedPositionController c(o); },
              ThrowsMessage<InvalidOptions>(HasSubstr("mass_kg")));
  o = {};
  o.max_thrust_n = 0.4;  // below the weight
  EXPECT_THAT([&] { CascadedPositionController c(o); },
              ThrowsMessage<InvalidOptions>(HasSubstr("max_thrust_n")));
  o = {};
  o.velocity_xy.derivative_filter_time_s = -1.0;  // PID options are checked too
  EXPECT_THROW(CascadedPositionController c(o), InvalidOptions);
}

struct FlightResult {
  double final_error_m = 0.0;
  double max_tilt_command_rad = 0.0;
  double max_tilt_rad = 0.0;
  double max_speed_mps = 0.0;
};

FlightResult Fly(const Eigen::Vector3d& start, const Eigen::Vector3d& target, double duration_s,
                 const testing::PointMassOptions& model = {}) {
  testing::PointMassQuadrotor vehicle(model, start);
  CascadedPositionController c;
  FlightResult r;
  for (int k = 0; k * 0.02 <= duration_s; ++k) {  // 50 Hz control
    const double t = k * 0.02;
    vehicle.AdvanceTo(t);
    const ControlOutput out = c.Update(vehicle.State(), To(target));
    EXPECT_EQ(out.status, ControlStatus::kOk);
    vehicle.Send(t, out.command);
    r.max_tilt_command_rad =
        std::max(r.max_tilt_command_rad, std::acos(FromEuler(out.command)(2, 2)));
    r.max_tilt_rad = std::max(r.max_tilt_rad, vehicle.tilt_rad());
    r.max_speed_mps = std::max(r.max_speed_mps, vehicle.v().head<2>().norm());
  }
  r.final_error_m = (vehicle.p() - target).norm();
  return r;
}

TEST(CascadedPositionController, PointMassReachesTheWaypointWithinTwoCentimetres) {
  const FlightResult r = Fly({0.0, 0.0, 0.5}, {1.5, -1.0, 1.2}, 10.0);
  EXPECT_LT(r.final_error_m, 0.02);
  EXPECT_LE(r.max_tilt_command_rad, 0.30 + 1e-9);
  EXPECT_LE(r.max_tilt_rad, 0.30 + 1e-6);
  EXPECT_LT(r.max_speed_mps, 1.2);  // the 1 m/s limit, a little overshoot of the inner loop
}

TEST(CascadedPositionController, IntegralRejectsAConstantDisturbance) {
  testing::PointMassOptions model;
  model.disturbance_n = Eigen::Vector3d(0.01, -0.01, -0.02);  // wind and a heavier payload
  model.drag_n_per_mps = Eigen::Vector3d(0.02, 0.02, 0.02);   // not what the controller assumes
  const FlightResult r = Fly({0.0, 0.0, 1.0}, {0.5, 0.5, 1.0}, 15.0, model);
  EXPECT_LT(r.final_error_m, 0.02);
}

}  // namespace
}  // namespace mavis::control
