// SonarHeight: tilt correction with a lever arm, dropout hold, spike rejection, floor steps
// (re-basing keeps the altitude continuous), climbs that are not steps, and bad readings.

#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/vo/sonar_height.h"

namespace mavis::vo {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr Timestamp kPeriod = 40'000'000;  // 25 Hz

RangeSample Range(int k, double range_m, bool valid = true) {
  return RangeSample{.t_ns = k * kPeriod, .range_m = range_m, .valid = valid};
}

TEST(SonarHeight, CorrectsTiltAndLeverArm) {
  SonarHeightOptions options;
  options.T_body_sonar = SE3d(SO3d::RotX(std::numbers::pi), Eigen::Vector3d(0.1, 0.0, -0.05));
  SonarHeight sonar(options);
  const double roll = 0.3, pitch = -0.2;
  const SO3d R_level_body = SO3d::RotY(pitch) * SO3d::RotX(roll);
  const double body_height = 1.2;
  // The sonar sits at R p below/beside the body; its axis points along R (-z_body).
  const Eigen::Vector3d p_sonar = R_level_body * options.T_body_sonar.translation();
  const Eigen::Vector3d axis = R_level_body * Eigen::Vector3d(0, 0, -1);
  const double range = (body_height + p_sonar.z()) / -axis.z();
  EXPECT_NEAR(range,
              (body_height - 0.05 * std::cos(roll) * std::cos(pitch) - 0.1 * std::sin(pitch)) /
                  (std::cos(roll) * std::cos(pitch)),
              1e-12);
  EXPECT_NEAR(sonar.BodyHeight(range, R_level_body), body_height, 1e-12);
  EXPECT_EQ(sonar.Add(Range(0, range), R_level_body), SonarReading::kInitialised);
  const HeightEstimate h = sonar.At(0);
  EXPECT_TRUE(h.valid);
  EXPECT_NEAR(h.height_m, body_height, 1e-12);
  EXPECT_NEAR(h.altitude_m, body_height, 1e-12);
  // Beyond max_tilt_deg the reading is refused.
  EXPECT_EQ(sonar.Add(Range(1, range), SO3d::RotX(0.8)), SonarReading::kTooTilted);
}

TEST(SonarHeight, HoldsThroughDropoutsForALimitedTime) {
  SonarHeight sonar;
  for (int k = 0; k < 10; ++k) sonar.Add(Range(k, 1.0), SO3d());
  EXPECT_EQ(sonar.Add(Range(10, 0.0, /*valid=*/false), SO3d()), SonarReading::kDropout);
  EXPECT_EQ(sonar.Add(Range(11, std::nan("")), SO3d()), SonarReading::kDropout);
  EXPECT_EQ(sonar.Add(Range(12, 50.0), SO3d()), SonarReading::kDropout);  // beyond max_range
  const HeightEstimate held = sonar.At(12 * kPeriod);
  EXPECT_TRUE(held.valid);
  EXPECT_NEAR(held.height_m, 1.0, 1e-9);
  EXPECT_NEAR(held.age_s, 0.12, 1e-12);
  EXPECT_GT(held.sigma_m, sonar.At(9 * kPeriod).sigma_m);
  EXPECT_TRUE(sonar.At(9 * kPeriod + 500'000'000).valid);  // 0.5 s: the limit
  EXPECT_FALSE(sonar.At(9 * kPeriod + 500'000'001).valid);
  EXPECT_FALSE(SonarHeight().At(0).valid) << "nothing before the first reading";
}

TEST(SonarHeight, DropsASpike) {
  SonarHeight sonar;
  for (int k = 0; k < 10; ++k) sonar.Add(Range(k, 1.0), SO3d());
  EXPECT_EQ(sonar.Add(Range(10, 0.4), SO3d()), SonarReading::kStepPending);
  EXPECT_TRUE(sonar.At(10 * kPeriod).step_pending);
  EXPECT_NEAR(sonar.At(10 * kPeriod).height_m, 1.0, 1e-9) << "held, not the spike";
  EXPECT_EQ(sonar.Add(Range(11, 1.0), SO3d()), SonarReading::kAccepted);
  EXPECT_FALSE(sonar.At(11 * kPeriod).step_pending);
  EXPECT_NEAR(sonar.At(11 * kPeriod).height_m, 1.0, 1e-9);
  EXPECT_EQ(sonar.floor_elevation_m(), 0.0);
}

TEST(SonarHeight, RebasesOnAFloorStepKeepingTheAltitudeContinuous) {
  SonarHeight sonar;
  std::vector<SonarReading> readings;
  // Hovering at 1.0 m; a 0.3 m platform slides under the sonar at reading 10.
  for (int k = 0; k < 20; ++k) readings.push_back(sonar.Add(Range(k, k < 10 ? 1.0 : 0.7), SO3d()));
  EXPECT_EQ(readings[10], SonarReading::kStepPending);
  EXPECT_EQ(readings[11], SonarReading::kStepAccepted);
  for (int k = 12; k < 20; ++k) EXPECT_EQ(readings[k], SonarReading::kAccepted) << k;
  EXPECT_NEAR(sonar.floor_elevation_m(), 0.3, 1e-9);
  const HeightEstimate h = sonar.At(19 * kPeriod);
  EXPECT_NEAR(h.height_m, 0.7, 1e-9);
  EXPECT_NEAR(h.altitude_m, 1.0, 1e-9);
  // And back down off the platform.
  for (int k = 20; k < 30; ++k) sonar.Add(Range(k, 1.0), SO3d());
  EXPECT_NEAR(sonar.floor_elevation_m(), 0.0, 1e-9);
  EXPECT_NEAR(sonar.At(29 * kPeriod).altitude_m, 1.0, 1e-9);
}

TEST(SonarHeight, FollowsAClimbWithoutCallingItAStep) {
  SonarHeight sonar;
  // 1.5 m/s is 6 cm per reading: within the 10 cm gate once the rate is tracked, and the
  // rate is tracked from the second reading on.
  for (int k = 0; k < 50; ++k) {
    const double h = 0.5 + 1.5 * ToSeconds(k * kPeriod);
    const SonarReading r = sonar.Add(Range(k, h), SO3d());
    EXPECT_TRUE(r == SonarReading::kAccepted || r == SonarReading::kInitialised) << k;
  }
  const HeightEstimate h = sonar.At(49 * kPeriod);
  EXPECT_NEAR(h.height_m, 0.5 + 1.5 * 1.96, 0.01);
  EXPECT_NEAR(h.vertical_velocity_mps, 1.5, 0.05);
  EXPECT_EQ(sonar.floor_elevation_m(), 0.0);
}

TEST(SonarHeight, RejectsBadOptions) {
  EXPECT_THAT([] { SonarHeight({.max_range_m = 0.01}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("max_range_m = 0.01, must be > 0.05")));
  SonarHeightOptions options;
  options.step_confirm_samples = 0;
  EXPECT_THAT([&] { SonarHeight{options}; },
              ThrowsMessage<InvalidOptions>(HasSubstr("step_confirm_samples = 0")));
}

}  // namespace
}  // namespace mavis::vo
