#include <cmath>
#include <numbers>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/sim/altimeter.h"
#include "mavis/sim/delay_line.h"
#include "mavis/sim/navdata_model.h"
#include "mavis/sim/range_sensor.h"
#include "mavis/sim/sample_clock.h"
#include "test_support.h"
#include "vehicle_test_util.h"

namespace mavis::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr Timestamp kMs = 1'000'000;

KinematicState At(double x, double y, double z, const SO3d& R = SO3d(), Timestamp t_ns = 0) {
  KinematicState s;
  s.t_ns = t_ns;
  s.T_world_body = SE3d(R, Eigen::Vector3d(x, y, z));
  return s;
}

TEST(StepFloorRayCaster, HitsTheFloorTheStepAndItsFace) {
  const testing::StepFloorRayCaster rays(1.0, 0.5);
  EXPECT_NEAR(rays.Cast({0, 0, 2}, {0, 0, -1}, 10)->distance_m, 2.0, 1e-12);
  EXPECT_NEAR(rays.Cast({2, 0, 2}, {0, 0, -3}, 10)->distance_m, 1.5, 1e-12);
  const auto face = rays.Cast({0, 0, 0.25}, {1, 0, 0}, 10);
  ASSERT_TRUE(face.has_value());
  EXPECT_NEAR(face->distance_m, 1.0, 1e-12);
  EXPECT_THAT(face->normal_world, mavis::testing::MatrixNear(Eigen::Vector3d(-1, 0, 0), 0.0));
  EXPECT_FALSE(rays.Cast({0, 0, 2}, {0, 0, 1}, 10).has_value());
  EXPECT_FALSE(rays.Cast({0, 0, 2}, {0, 0, -1}, 1.5).has_value());
}

TEST(RangeSensor, ReadsTheFloorAndTheStepBelow) {
  const testing::StepFloorRayCaster rays(1.0, 0.5);
  RangeSensor sonar({.noise_sigma_m = 0.0});
  EXPECT_DOUBLE_EQ(sonar.Sample(At(0.0, 0.0, 1.5), rays).range_m, 1.5);
  EXPECT_DOUBLE_EQ(sonar.Sample(At(2.0, 0.0, 1.5), rays).range_m, 1.0);
  // Crossing the step: the range drops by the step height.
  std::vector<double> ranges;
  for (double x = 0.0; x < 2.0; x += 0.1)
    ranges.push_back(sonar.Sample(At(x, 0, 1.5), rays).range_m);
  EXPECT_DOUBLE_EQ(ranges.front() - ranges.back(), 0.5);
}

TEST(RangeSensor, TiltGivesTheSlantRange) {
  const testing::StepFloorRayCaster rays(10.0, 0.5);
  RangeSensor sonar({.noise_sigma_m = 0.0});
  const double roll = 0.3, pitch = -0.2;
  const SO3d R = SO3d::RotY(pitch) * SO3d::RotX(roll);
  EXPECT_NEAR(sonar.Sample(At(0.0, 0.0, 1.2, R), rays).range_m,
              1.2 / (std::cos(roll) * std::cos(pitch)), 1e-12);
}

TEST(RangeSensor, ReportsLostEchoesAsInvalid) {
  const testing::StepFloorRayCaster rays(1.0, 0.5);
  RangeSensor sonar({.min_range_m = 0.2, .max_range_m = 3.0, .noise_sigma_m = 0.0});
  EXPECT_FALSE(sonar.Sample(At(0, 0, 4.0), rays).valid);  // beyond max range
  EXPECT_FALSE(sonar.Sample(At(0, 0, 0.1), rays).valid);  // inside the dead zone
  EXPECT_FALSE(sonar.Sample(At(0, 0, 1.0, SO3d::RotX(std::numbers::pi)), rays).valid);  // sky
  EXPECT_TRUE(sonar.Sample(At(0, 0, 2.9), rays).valid);
  EXPECT_EQ(sonar.Sample(At(0, 0, 4.0), rays).range_m, 0.0);
}

TEST(RangeSensor, NoiseAndDropoutsHaveTheConfiguredStatistics) {
  const testing::StepFloorRayCaster rays(100.0, 0.5);
  RangeSensor sonar({.noise_sigma_m = 0.02, .dropout_probability = 0.25});
  int invalid = 0;
  double sum = 0.0, sum_sq = 0.0;
  int n = 0;
  for (int i = 0; i < 20000; ++i) {
    const RangeSample s = sonar.Sample(At(0, 0, 1.0, SO3d(), i), rays);
    if (!s.valid) {
      ++invalid;
      continue;
    }
    sum += s.range_m - 1.0;
    sum_sq += (s.range_m - 1.0) * (s.range_m - 1.0);
    ++n;
  }
  EXPECT_NEAR(invalid / 20000.0, 0.25, 0.015);
  EXPECT_NEAR(sum / n, 0.0, 0.002);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.02, 0.001);
}

TEST(RangeSensor, OptionsAreChecked) {
  EXPECT_THAT([] { RangeSensor({.min_range_m = 2.0, .max_range_m = 1.0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("max_range_m = 1")));
}

TEST(Altimeter, WhiteNoiseAroundTheHeightAboveTakeOff) {
  Altimeter baro({.reference_altitude_m = 0.3, .noise_sigma_m = 0.1, .drift_sigma_m = 0.0});
  double sum = 0.0, sum_sq = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double e = baro.Sample(At(0, 0, 2.3, SO3d(), (i + 1) * 20 * kMs)).altitude_m - 2.0;
    sum += e;
    sum_sq += e * e;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.003);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.1, 0.004);
}

TEST(Altimeter, DriftIsAGaussMarkovProcess) {
  Altimeter baro(
      {.rate_hz = 10.0, .noise_sigma_m = 0.0, .drift_sigma_m = 0.5, .drift_time_constant_s = 10.0});
  std::vector<double> drift;
  for (int i = 0; i < 60000; ++i)
    drift.push_back(baro.Sample(At(0, 0, 0, SO3d(), (i + 1) * 100 * kMs)).altitude_m);
  EXPECT_EQ(drift.front(), 0.0);  // zeroed at take-off
  double sum_sq = 0.0, lagged = 0.0;
  const int lag = 100;  // one time constant
  for (std::size_t i = 0; i < drift.size(); ++i) {
    sum_sq += drift[i] * drift[i];
    if (i + lag < drift.size()) lagged += drift[i] * drift[i + lag];
  }
  const double variance = sum_sq / drift.size();
  EXPECT_NEAR(std::sqrt(variance), 0.5, 0.075);
  EXPECT_NEAR(lagged / (drift.size() - lag) / variance, std::exp(-1.0), 0.1);
}

TEST(NavdataModel, VelocityIsInTheHeadingFrameAndDelayed) {
  NavdataModel navdata({.velocity_delay_s = 0.04,
                        .velocity_time_constant_s = 0.0,
                        .velocity_noise_sigma_mps = 0.0,
                        .attitude_noise_sigma_rad = 0.0,
                        .yaw_drift_rad_per_sqrt_s = 0.0,
                        .altitude_noise_sigma_m = 0.0});
  const SO3d R = SO3d::RotZ(std::numbers::pi / 2) * SO3d::RotX(0.1);
  SampleClock clock(200.0, 0);
  Timestamp first_moving = -1;
  for (; clock.next_ns() <= 500 * kMs; clock.Advance()) {
    const Timestamp t = clock.next_ns();
    KinematicState s = At(0, 0, 1.0, R, t);
    if (t >= 200 * kMs) s.v_world = Eigen::Vector3d(0.0, 1.0, 0.3);  // flying along heading
    const NavdataSample n = navdata.Sample(s);
    if (first_moving < 0 && n.v_body.x() > 0.5) first_moving = t;
    if (t == 400 * kMs) {
      EXPECT_THAT(n.v_body, mavis::testing::MatrixNear(Eigen::Vector3d(1.0, 0.0, 0.0), 1e-12));
      EXPECT_NEAR(n.rpy_rad.x(), 0.1, 1e-12);
      EXPECT_NEAR(n.rpy_rad.z(), std::numbers::pi / 2, 1e-12);
      EXPECT_NEAR(n.altitude_m, 1.0, 1e-12);
    }
  }
  EXPECT_EQ(first_moving, 240 * kMs);  // exactly the 40 ms delay
}

TEST(NavdataModel, AltitudeComesFromTheFloorBelow) {
  const testing::StepFloorRayCaster rays(1.0, 0.5);
  NavdataModel navdata({.altitude_noise_sigma_m = 0.0});
  EXPECT_NEAR(navdata.Sample(At(2.0, 0, 1.5, SO3d(), 1), &rays).altitude_m, 1.0, 1e-12);
}

TEST(DelayLine, ReleasesValuesExactlyAfterTheDelay) {
  DelayLine<int> line(30 * kMs);
  line.Push(0, 1);
  line.Push(10 * kMs, 2);
  EXPECT_FALSE(line.PopLatest(30 * kMs - 1).has_value());
  EXPECT_EQ(line.PopLatest(30 * kMs), 1);
  EXPECT_EQ(line.PopOldest(45 * kMs)->second, 2);
  EXPECT_TRUE(line.empty());
}

TEST(SampleClock, TicksWithoutAccumulatingRounding) {
  SampleClock clock(30.0, 7);
  EXPECT_EQ(clock.TimeOf(3), 7 + 100'000'000);
  EXPECT_EQ(clock.TimeOf(30'000'000), 7 + 1'000'000'000'000'000);
  clock.SkipTo(1'000'000'000);
  EXPECT_EQ(clock.index(), 30);
}

}  // namespace
}  // namespace mavis::sim
