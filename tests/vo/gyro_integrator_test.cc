// Gyro integration between frames, accelerometer tilt and the yaw-free attitude.

#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/vo/gyro_integrator.h"
#include "test_support.h"

namespace mavis::vo {
namespace {

using mavis::testing::MatrixNear;
using ::testing::HasSubstr;

constexpr Timestamp kMs = 1'000'000;

std::vector<ImuSample> Samples(Timestamp t0, Timestamp t1, Timestamp period,
                               const std::function<Eigen::Vector3d(double)>& omega) {
  std::vector<ImuSample> samples;
  for (Timestamp t = t0; t <= t1; t += period) {
    ImuSample s;
    s.t_ns = t;
    s.omega_body = omega(ToSeconds(t));
    samples.push_back(s);
  }
  return samples;
}

TEST(IntegrateGyro, ConstantRateIsExactBetweenSamples) {
  const Eigen::Vector3d omega(0.3, -1.2, 2.0);
  const auto samples = Samples(0, 100 * kMs, 5 * kMs, [&](double) { return omega; });
  // An interval that starts and ends between samples.
  const GyroIntegration g =
      IntegrateGyro(samples, 12 * kMs + 345, 47 * kMs + 1, Eigen::Vector3d::Zero(), 0.01);
  ASSERT_TRUE(g.ok) << g.message;
  const double dt = ToSeconds(47 * kMs + 1 - 12 * kMs - 345);
  EXPECT_THAT(g.R_b1_b2.matrix(), MatrixNear(SO3d::Exp(omega * dt).matrix(), 1e-12));
  EXPECT_EQ(g.num_samples, 7);  // 15, 20, ..., 45 ms
  EXPECT_NEAR(g.max_gap_s, 0.005, 1e-12);
}

TEST(IntegrateGyro, LinearRateAboutAFixedAxisIsExact) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -1).normalized();
  const auto samples =
      Samples(0, 200 * kMs, 5 * kMs, [&](double t) { return axis * (0.5 + 4.0 * t); });
  const GyroIntegration g =
      IntegrateGyro(samples, 20 * kMs, 120 * kMs, Eigen::Vector3d::Zero(), 0.01);
  ASSERT_TRUE(g.ok);
  // angle = integral of 0.5 + 4 t from 0.02 to 0.12 s.
  const double angle = 0.5 * 0.1 + 2.0 * (0.12 * 0.12 - 0.02 * 0.02);
  EXPECT_THAT(g.R_b1_b2.matrix(), MatrixNear(SO3d::Exp(axis * angle).matrix(), 1e-12));
}

TEST(IntegrateGyro, SubtractsTheBiasAndHandlesAnEmptyInterval) {
  const Eigen::Vector3d bias(0.01, -0.02, 0.005);
  const auto samples = Samples(0, 50 * kMs, 5 * kMs, [&](double) { return bias; });
  const GyroIntegration g = IntegrateGyro(samples, 0, 50 * kMs, bias, 0.01);
  ASSERT_TRUE(g.ok);
  EXPECT_LT(g.R_b1_b2.angle(), 1e-15);
  EXPECT_TRUE(IntegrateGyro(samples, 10 * kMs, 10 * kMs, bias, 0.01).ok);
}

TEST(IntegrateGyro, RefusesGapsAndMissingSamples) {
  auto samples = Samples(0, 100 * kMs, 5 * kMs, [](double) { return Eigen::Vector3d(0, 0, 1); });
  samples.erase(samples.begin() + 8, samples.begin() + 12);  // 35..55 ms missing
  const GyroIntegration gap =
      IntegrateGyro(samples, 20 * kMs, 80 * kMs, Eigen::Vector3d::Zero(), 0.02);
  EXPECT_FALSE(gap.ok);
  EXPECT_THAT(gap.message, HasSubstr("gap of 25.0 ms"));
  EXPECT_TRUE(IntegrateGyro(samples, 20 * kMs, 80 * kMs, Eigen::Vector3d::Zero(), 0.03).ok);
  // Samples that stop before the interval ends, or have not begun.
  EXPECT_FALSE(IntegrateGyro(samples, 90 * kMs, 140 * kMs, Eigen::Vector3d::Zero(), 0.02).ok);
  EXPECT_FALSE(IntegrateGyro(samples, -60 * kMs, -10 * kMs, Eigen::Vector3d::Zero(), 0.02).ok);
  EXPECT_THAT(IntegrateGyro({}, 0, 10 * kMs, Eigen::Vector3d::Zero(), 0.02).message,
              HasSubstr("no gyro samples"));
  EXPECT_FALSE(IntegrateGyro(samples, 50 * kMs, 40 * kMs, Eigen::Vector3d::Zero(), 0.02).ok);
}

TEST(Tilt, AccelerometerAndAttitudeGiveRollAndPitch) {
  const double roll = 0.2, pitch = -0.15, yaw = 2.5;
  const SO3d R_level_body = SO3d::RotY(pitch) * SO3d::RotX(roll);
  const SO3d R_world_body = SO3d::RotZ(yaw) * R_level_body;
  EXPECT_THAT(LevelFromAttitude(R_world_body).matrix(), MatrixNear(R_level_body.matrix(), 1e-12));
  std::vector<ImuSample> samples(10);
  for (ImuSample& s : samples) {
    s.accel_body = R_world_body.inverse() * Eigen::Vector3d(0, 0, 9.80665);
  }
  const std::optional<SO3d> tilt = TiltFromAccelerometer(samples);
  ASSERT_TRUE(tilt.has_value());
  EXPECT_THAT(tilt->matrix(), MatrixNear(R_level_body.matrix(), 1e-12));
  // Free fall or garbage is no attitude.
  for (ImuSample& s : samples) s.accel_body = Eigen::Vector3d(0.1, 0, 0.2);
  EXPECT_FALSE(TiltFromAccelerometer(samples).has_value());
  EXPECT_FALSE(TiltFromAccelerometer({}).has_value());
}

}  // namespace
}  // namespace mavis::vo
