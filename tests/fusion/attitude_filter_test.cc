#include "mavis/fusion/attitude_filter.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/constants.h"
#include "mavis/base/errors.h"
#include "mavis/base/rng.h"

namespace mavis::fusion {
namespace {

constexpr Timestamp kImuPeriodNs = 5'000'000;  // 200 Hz

// The IMU reading of a body with attitude R, rate omega (body) and world acceleration a.
ImuSample Reading(Timestamp t_ns, const SO3d& R, const Eigen::Vector3d& omega,
                  const Eigen::Vector3d& a_world = Eigen::Vector3d::Zero()) {
  return ImuSample{.t_ns = t_ns,
                   .omega_body = omega,
                   .accel_body = R.inverse() * (a_world + Eigen::Vector3d(0, 0, kStandardGravity))};
}

double AngleDeg(const SO3d& a, const SO3d& b) {
  return (a.inverse() * b).Log().norm() * 180.0 / std::numbers::pi;
}

TEST(AttitudeFilterTest, InitialisesLevelFromGravity) {
  const SO3d R = SO3d::RotY(0.2) * SO3d::RotX(-0.1);
  AttitudeFilter filter;
  filter.InitialiseFromAccelerometer(Reading(0, R, Eigen::Vector3d::Zero()));
  EXPECT_LT(AngleDeg(filter.estimate().R_world_body, R), 1e-9);
}

TEST(AttitudeFilterTest, IntegratesNoiseFreeGyroExactlyWithoutCorrectionDrift) {
  // A constant yaw rate at constant tilt: the truth is R(t) = R0 Exp(omega t), and the
  // accelerometer agrees with it, so the correction term stays zero.
  const SO3d R0 = SO3d::RotX(0.15);
  const Eigen::Vector3d omega(0.0, 0.0, 0.5);
  AttitudeFilter filter;
  filter.Initialise(0, R0);
  SO3d truth = R0;
  for (int k = 1; k <= 2000; ++k) {
    truth = R0 * SO3d::Exp(omega * ToSeconds(k * kImuPeriodNs));
    ASSERT_EQ(filter.Update(Reading(k * kImuPeriodNs, truth, omega)), FilterStatus::kAccepted);
  }
  EXPECT_LT(AngleDeg(filter.estimate().R_world_body, truth), 1e-3);
}

TEST(AttitudeFilterTest, ConvergesFromAWrongTiltAndEstimatesGyroBias) {
  const SO3d truth = SO3d::RotZ(0.3);
  const Eigen::Vector3d bias(0.01, -0.02, 0.0);  // rad/s on roll and pitch
  AttitudeFilterOptions options;
  options.kp_rad_s = 2.0;
  options.ki_rad_s2 = 0.2;
  AttitudeFilter filter(options);
  filter.Initialise(0, SO3d::RotZ(0.3) * SO3d::RotX(0.2));  // 11.5 deg roll error
  for (int k = 1; k <= 200 * 60; ++k) {
    filter.Update(Reading(k * kImuPeriodNs, truth, bias));
  }
  const Eigen::Vector3d rpy_error = (truth.inverse() * filter.estimate().R_world_body).Log();
  EXPECT_LT(std::hypot(rpy_error.x(), rpy_error.y()), 1e-3);
  EXPECT_NEAR(filter.estimate().gyro_bias.x(), bias.x(), 1e-3);
  EXPECT_NEAR(filter.estimate().gyro_bias.y(), bias.y(), 1e-3);
}

TEST(AttitudeFilterTest, KnownAccelerationKeepsTiltRightWhileAccelerating) {
  // Level vehicle pushed at 2 m/s^2 along x (a sled): the accelerometer alone would tilt the
  // estimate by atan(2 / g) = 11.5 deg; with the acceleration given it stays level.
  const SO3d truth;
  const Eigen::Vector3d a_world(2.0, 0.0, 0.0);
  AttitudeFilter with_acceleration;
  AttitudeFilter without_acceleration;
  with_acceleration.Initialise(0, truth);
  without_acceleration.Initialise(0, truth);
  for (int k = 1; k <= 200 * 10; ++k) {
    const ImuSample imu = Reading(k * kImuPeriodNs, truth, Eigen::Vector3d::Zero(), a_world);
    with_acceleration.Update(imu, a_world);
    without_acceleration.Update(imu);
  }
  EXPECT_LT(AngleDeg(with_acceleration.estimate().R_world_body, truth), 0.01);
  EXPECT_GT(AngleDeg(without_acceleration.estimate().R_world_body, truth), 5.0);
}

TEST(AttitudeFilterTest, NoisyHoverStaysWithinADegree) {
  Rng rng(7);
  const SO3d truth = SO3d::RotY(0.05);
  AttitudeFilter filter;
  filter.Initialise(0, truth);
  double worst_deg = 0.0;
  for (int k = 1; k <= 200 * 30; ++k) {
    ImuSample imu = Reading(k * kImuPeriodNs, truth, Eigen::Vector3d::Zero());
    imu.omega_body += rng.Gaussian3(0.003);  // ~ADIS16448 white noise at 200 Hz
    imu.accel_body += rng.Gaussian3(0.03);
    filter.Update(imu);
    worst_deg = std::max(worst_deg, AngleDeg(filter.estimate().R_world_body, truth));
  }
  EXPECT_LT(worst_deg, 1.0);
}

TEST(AttitudeFilterTest, RejectsBadSamplesWithoutChangingTheState) {
  AttitudeFilter filter;
  filter.Initialise(10 * kImuPeriodNs, SO3d());
  ImuSample nan = Reading(11 * kImuPeriodNs, SO3d(), Eigen::Vector3d::Zero());
  nan.omega_body.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(filter.Update(nan), FilterStatus::kInvalidInput);
  EXPECT_EQ(filter.Update(Reading(9 * kImuPeriodNs, SO3d(), Eigen::Vector3d::Zero())),
            FilterStatus::kOutOfOrder);
  EXPECT_EQ(filter.Update(Reading(10 * kImuPeriodNs, SO3d(), Eigen::Vector3d::Zero())),
            FilterStatus::kDuplicateTime);
  EXPECT_EQ(filter.estimate().t_ns, 10 * kImuPeriodNs);
  EXPECT_TRUE(filter.estimate().R_world_body.matrix().allFinite());
}

TEST(AttitudeFilterTest, BadOptionsNameTheField) {
  AttitudeFilterOptions options;
  options.kp_rad_s = -1.0;
  EXPECT_THAT([&] { AttitudeFilter filter(options); },
              ::testing::ThrowsMessage<InvalidOptions>(::testing::HasSubstr("kp_rad_s")));
}

}  // namespace
}  // namespace mavis::fusion
