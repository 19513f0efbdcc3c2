// FlowKalmanFilter: timestamps, IMU prediction, VO coasting and gating, delayed measurements,
// sonar tilt correction and floor steps.

#include "mavis/fusion/flow_kalman_filter.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "test_support.h"

namespace mavis::fusion {
namespace {

using ::mavis::testing::MatrixNear;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr Timestamp kMs = 1'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Vector3d AccelAt(Timestamp t_ns) {
  const double t = ToSeconds(t_ns);
  return Eigen::Vector3d(std::sin(3.0 * t), 0.5 * std::cos(2.0 * t), 0.2 * std::sin(t));
}

TEST(WorldAcceleration, IsZeroAtRestAndRemovesGravity) {
  Rng rng(3);
  for (int i = 0; i < 10; ++i) {
    const SO3d R = ::mavis::testing::RandomRotation(rng);
    const Eigen::Vector3d f_body = R.inverse() * Eigen::Vector3d(0.0, 0.0, kStandardGravity);
    EXPECT_THAT(WorldAcceleration(f_body, R), MatrixNear(Eigen::Vector3d::Zero(), 1e-12));
  }
  EXPECT_THAT(WorldAcceleration(Eigen::Vector3d(1.0, 0.0, kStandardGravity), SO3d()),
              MatrixNear(Eigen::Vector3d(1.0, 0.0, 0.0), 1e-12));
}

TEST(FlowKalmanFilter, RejectsInputsBeforeInitialisation) {
  FlowKalmanFilter f;
  EXPECT_EQ(f.Predict(10, Eigen::Vector3d::Zero()).status, FilterStatus::kNotInitialised);
  EXPECT_EQ(f.UpdateHeight(10, 1.0, 0.01).status, FilterStatus::kNotInitialised);
  EXPECT_EQ(f.UpdateVelocity({}).status, FilterStatus::kNotInitialised);
}

TEST(FlowKalmanFilter, RejectsOutOfOrderDuplicateAndNonFiniteImu) {
  FlowKalmanFilter f;
  f.Initialise(100 * kMs, Eigen::Vector3d(0.0, 0.0, 1.0));
  ASSERT_EQ(f.Predict(105 * kMs, Eigen::Vector3d(1.0, 0.0, 0.0)).status, FilterStatus::kAccepted);
  const FlowFilterEstimate before = f.Estimate();

  const FusionResult dup = f.Predict(105 * kMs, Eigen::Vector3d::Zero());
  EXPECT_EQ(dup.status, FilterStatus::kDuplicateTime);
  EXPECT_THAT(dup.reason, HasSubstr("dt = 0"));
  const FusionResult old = f.Predict(101 * kMs, Eigen::Vector3d::Zero());
  EXPECT_EQ(old.status, FilterStatus::kOutOfOrder);
  EXPECT_THAT(old.reason, HasSubstr("0.004000 s before"));
  ImuSample imu;
  imu.t_ns = 110 * kMs;
  imu.accel_body = Eigen::Vector3d(kNaN, 0.0, 9.8);
  EXPECT_EQ(f.PredictImu(imu, SO3d()).status, FilterStatus::kInvalidInput);

  const FlowFilterEstimate after = f.Estimate();
  EXPECT_EQ(after.t_ns, before.t_ns);
  EXPECT_EQ(after.p_world, before.p_world);
  EXPECT_EQ(after.velocity_covariance, before.velocity_covariance);
}

TEST(FlowKalmanFilter, ImuPredictionIntegratesWorldAcceleration) {
  FlowKalmanFilter f;
  f.Initialise(0, Eigen::Vector3d::Zero());
  // Pitched by 0.1 rad with thrust holding height: accelerates along +x by g tan(0.1).
  const SO3d R = SO3d::RotY(0.1);
  ImuSample imu;
  imu.accel_body = Eigen::Vector3d(0.0, 0.0, kStandardGravity / std::cos(0.1));
  for (int i = 1; i <= 200; ++i) {
    imu.t_ns = i * 5 * kMs;
    ASSERT_EQ(f.PredictImu(imu, R).status, FilterStatus::kAccepted);
  }
  const double a = kStandardGravity * std::tan(0.1);
  EXPECT_NEAR(f.Estimate().v_world.x(), a * 1.0, 1e-9);
  EXPECT_NEAR(f.Estimate().p_world.x(), 0.5 * a, 1e-9);
  EXPECT_NEAR(f.Estimate().p_world.z(), 0.0, 1e-9);
}

TEST(FlowKalmanFilter, LowQualityVelocityCoastsWithGrowingCovariance) {
  FlowKalmanFilterOptions o;
  o.horizontal.accel_noise_psd = 0.2;
  FlowKalmanFilter with_vo(o), imu_only(o);
  with_vo.Initialise(0, Eigen::Vector3d::Zero());
  imu_only.Initialise(0, Eigen::Vector3d::Zero());
  VelocityMeasurement m;
  m.quality = 0.1;  // below min_velocity_quality 0.3
  for (int i = 1; i <= 100; ++i) {
    const Timestamp t = i * 10 * kMs;
    with_vo.Predict(t, Eigen::Vector3d::Zero());
    imu_only.Predict(t, Eigen::Vector3d::Zero());
    m.t_ns = t;
    const FusionResult r = with_vo.UpdateVelocity(m);
    ASSERT_EQ(r.status, FilterStatus::kCoasting);
    EXPECT_THAT(r.reason, HasSubstr("coasting"));
  }
  const FlowFilterEstimate e = with_vo.Estimate();
  EXPECT_TRUE(e.coasting);
  EXPECT_EQ(e.velocity_covariance, imu_only.Estimate().velocity_covariance);
  // Initial sigma 0.5 m/s plus q T over T = 1 s.
  EXPECT_NEAR(e.velocity_covariance(0, 0), 0.25 + 0.2 * 1.0, 1e-12);

  m.quality = 0.9;
  m.t_ns = 1000 * kMs;
  EXPECT_EQ(with_vo.UpdateVelocity(m).status, FilterStatus::kAccepted);
  EXPECT_FALSE(with_vo.Estimate().coasting);
  EXPECT_LT(with_vo.Estimate().velocity_covariance(0, 0), 0.05 * 0.05);
}

TEST(FlowKalmanFilter, VelocityOutlierIsRejectedByTheJointGate) {
  FlowKalmanFilter f;
  f.Initialise(0, Eigen::Vector3d::Zero());
  VelocityMeasurement m;
  for (int i = 1; i <= 50; ++i) {
    m.t_ns = i * 20 * kMs;
    f.Predict(m.t_ns, Eigen::Vector3d::Zero());
    ASSERT_EQ(f.UpdateVelocity(m).status, FilterStatus::kAccepted);
  }
  const FlowFilterEstimate before = f.Estimate();
  m.t_ns = 1020 * kMs;
  f.Predict(m.t_ns, Eigen::Vector3d::Zero());
  m.v_world = Eigen::Vector3d(0.5, -0.4, 0.0);  // ~10 sigma
  const FusionResult r = f.UpdateVelocity(m);
  EXPECT_EQ(r.status, FilterStatus::kRejectedByGate);
  EXPECT_GT(r.nis, 16.27);
  EXPECT_THAT(r.reason, HasSubstr("chi-square(3)"));
  EXPECT_EQ(f.Estimate().v_world, before.v_world);
  // Horizontal only: two dof.
  m.horizontal_only = true;
  EXPECT_THAT(f.UpdateVelocity(m).reason, HasSubstr("chi-square(2)"));
}

// Flies [0, 400 ms] with 5 ms IMU steps, sonar every 50 ms and VO velocities taken at 100,
// 200 and 203 ms (the last one between IMU steps), each either processed when taken or
// delivered 80-150 ms late, after other measurements of the same axes.
FlowKalmanFilter RunWithVelocities(bool delayed, std::vector<FusionResult>* results) {
  FlowKalmanFilterOptions o;
  o.horizontal.accel_noise_psd = 0.1;
  o.vertical.accel_noise_psd = 0.3;
  FlowKalmanFilter f(o);
  f.Initialise(0, Eigen::Vector3d(0.1, 0.2, 1.0), Eigen::Vector3d(0.3, -0.1, 0.0));
  std::vector<std::pair<Timestamp, VelocityMeasurement>> vo;  // (delivery time, measurement)
  for (const auto& [t_ms, late_ms] : {std::pair{100, 150}, {200, 80}, {203, 120}}) {
    VelocityMeasurement m;
    m.t_ns = t_ms * kMs;
    m.v_world = Eigen::Vector3d(0.5, 0.1, 0.05) + 0.001 * t_ms * Eigen::Vector3d(1.0, -1.0, 0.5);
    m.sigma_mps = Eigen::Vector3d(0.1, 0.1, 0.2);
    vo.push_back({(t_ms + (delayed ? late_ms : 0)) * kMs, m});
  }
  for (Timestamp t = 5 * kMs; t <= 400 * kMs; t += 5 * kMs) {
    // In order, the VO at 203 ms comes before the IMU step that ends at 205 ms.
    for (const auto& [deliver, m] : vo) {
      if (deliver > t - 5 * kMs && deliver < t) results->push_back(f.UpdateVelocity(m));
    }
    // Constant over (190, 210] ms, so that the in-order run's extrapolation from 200 to 203 ms
    // with the last input sees the same acceleration as the delayed run's split IMU step.
    f.Predict(t, AccelAt((t + 5 * kMs) / (20 * kMs) * (20 * kMs)));
    for (const auto& [deliver, m] : vo) {
      if (deliver == t) results->push_back(f.UpdateVelocity(m));
    }
    if (t % (50 * kMs) == 0) f.UpdateHeight(t, 1.0 + 0.1 * ToSeconds(t), 0.02);
  }
  return f;
}

TEST(FlowKalmanFilter, DelayedMeasurementsGiveTheInOrderResult) {
  std::vector<FusionResult> in_order, late;
  const FlowKalmanFilter a = RunWithVelocities(false, &in_order);
  const FlowKalmanFilter b = RunWithVelocities(true, &late);
  ASSERT_EQ(in_order.size(), 3u);
  ASSERT_EQ(late.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(late[k].status, FilterStatus::kAccepted) << late[k].reason;
    EXPECT_GT(late[k].delay_s, 0.07);
  }
  // Updates at one instant commute, so the order of the sonar and VO updates at 100 and 200 ms
  // does not matter either.
  for (int i = 0; i < 3; ++i) {
    EXPECT_THAT(b.axis(i).state(), MatrixNear(a.axis(i).state(), 1e-12)) << i;
    EXPECT_THAT(b.axis(i).covariance(), MatrixNear(a.axis(i).covariance(), 1e-12)) << i;
  }
}

TEST(FlowKalmanFilter, TooOldAndTooFarAheadMeasurementsAreRejected) {
  FlowKalmanFilterOptions o;
  o.max_delay_ns = 100 * kMs;
  o.max_extrapolation_ns = 20 * kMs;
  FlowKalmanFilter f(o);
  f.Initialise(1000 * kMs, Eigen::Vector3d(0.0, 0.0, 1.0));
  for (Timestamp t = 1005 * kMs; t <= 1500 * kMs; t += 5 * kMs)
    f.Predict(t, Eigen::Vector3d::Zero());
  const FusionResult old = f.UpdateHeight(1350 * kMs, 1.0, 0.01);
  EXPECT_EQ(old.status, FilterStatus::kTooOld);
  EXPECT_THAT(old.reason, HasSubstr("0.150 s late"));
  EXPECT_EQ(f.UpdateHeight(1450 * kMs, 1.0, 0.01).status, FilterStatus::kAccepted);
  const FusionResult ahead = f.UpdateHeight(1600 * kMs, 1.0, 0.01);
  EXPECT_EQ(ahead.status, FilterStatus::kTooFarAhead);
  EXPECT_THAT(ahead.reason, HasSubstr("0.100 s ahead"));
  // Slightly ahead: the filter extrapolates to the measurement time.
  EXPECT_EQ(f.UpdateHeight(1510 * kMs, 1.0, 0.01).status, FilterStatus::kAccepted);
  EXPECT_EQ(f.t_ns(), 1510 * kMs);
  EXPECT_EQ(f.UpdateHeight(1510 * kMs, kNaN, 0.01).status, FilterStatus::kInvalidInput);
  EXPECT_EQ(f.UpdateHeight(1510 * kMs, 1.0, 0.0).status, FilterStatus::kInvalidInput);
}

TEST(FlowKalmanFilter, SonarIsTiltCorrectedAndDropoutsRejected) {
  FlowKalmanFilterOptions o;
  o.vertical.initial_position_sigma_m = 0.5;
  FlowKalmanFilter f(o);
  f.Initialise(0, Eigen::Vector3d(0.0, 0.0, 1.2));
  const SO3d R = SO3d::RotX(0.3);
  RangeSample r;
  r.range_m = 1.0 / std::cos(0.3);  // 1.0 m straight down
  for (int i = 1; i <= 40; ++i) {
    r.t_ns = i * 50 * kMs;
    f.Predict(r.t_ns, Eigen::Vector3d::Zero());
    ASSERT_EQ(f.UpdateSonar(r, R).status, FilterStatus::kAccepted) << i;
  }
  EXPECT_NEAR(f.Estimate().p_world.z(), 1.0, 0.01);

  r.valid = false;
  EXPECT_THAT(f.UpdateSonar(r, R).reason, HasSubstr("dropout"));
  r.valid = true;
  r.range_m = 9.0;
  EXPECT_EQ(f.UpdateSonar(r, R).status, FilterStatus::kInvalidInput);
  r.range_m = 1.0;
  EXPECT_THAT(f.UpdateSonar(r, SO3d::RotY(1.0)).reason, HasSubstr("tilt"));
}

struct FloorStepRun {
  double max_z_error_m = 0.0;
  double floor_offset_m = 0.0;
  int num_rejected = 0;
  int num_rebased = 0;
};

// Hovers at 1.0 m over a floor that steps up by 0.3 m at 2 s (a box), with VO velocity at
// 50 Hz and sonar at 20 Hz (sigma 1 cm).
FloorStepRun FlyOverFloorStep(int rebase_after) {
  FlowKalmanFilterOptions o;
  o.rebase_after_rejections = rebase_after;
  o.sonar_sigma_m = 0.01;
  FlowKalmanFilter f(o);
  f.Initialise(0, Eigen::Vector3d(0.0, 0.0, 1.0));
  Rng rng(5);
  FloorStepRun run;
  for (Timestamp t = 5 * kMs; t <= 4000 * kMs; t += 5 * kMs) {
    f.Predict(t, Eigen::Vector3d(rng.Gaussian(0.0, 0.05), rng.Gaussian(0.0, 0.05), 0.0));
    if (t % (20 * kMs) == 0) {
      VelocityMeasurement m;
      m.t_ns = t;
      m.v_world = rng.Gaussian3(0.03);
      f.UpdateVelocity(m);
    }
    if (t % (50 * kMs) == 0) {
      const double floor = t >= 2000 * kMs ? 0.3 : 0.0;
      RangeSample r;
      r.t_ns = t;
      r.range_m = 1.0 - floor + rng.Gaussian(0.0, 0.01);
      const FusionResult res = f.UpdateSonar(r, SO3d());
      run.num_rejected += res.status == FilterStatus::kRejectedByGate;
      run.num_rebased += res.rebased;
    }
    run.max_z_error_m = std::max(run.max_z_error_m, std::abs(f.Estimate().p_world.z() - 1.0));
  }
  run.floor_offset_m = f.floor_offset_m();
  return run;
}

TEST(FlowKalmanFilter, FloorStepIsGatedAndRebased) {
  const FloorStepRun run = FlyOverFloorStep(/*rebase_after=*/3);
  EXPECT_EQ(run.num_rebased, 1);
  EXPECT_EQ(run.num_rejected, 2);  // the third consistent rejection re-bases and is applied
  EXPECT_NEAR(run.floor_offset_m, 0.3, 0.02);
  EXPECT_LT(run.max_z_error_m, 0.03);  // no 30 cm jump in the world height
}

TEST(FlowKalmanFilter, FloorStepWithoutRebaseIsOnlyGated) {
  const FloorStepRun run = FlyOverFloorStep(/*rebase_after=*/0);
  EXPECT_EQ(run.num_rebased, 0);
  EXPECT_GE(run.num_rejected, 30);  // every sonar sample after the step
  EXPECT_EQ(run.floor_offset_m, 0.0);
  EXPECT_LT(run.max_z_error_m, 0.05);
}

TEST(FlowKalmanFilter, OptionsCheckNamesTheField) {
  FlowKalmanFilterOptions o;
  o.max_sonar_range_m = 0.0;
  EXPECT_THAT([&] { FlowKalmanFilter f(o); },
              ThrowsMessage<InvalidOptions>(HasSubstr("max_sonar_range_m")));
  o = {};
  o.velocity_gate_probability = 1.0;
  EXPECT_THAT([&] { FlowKalmanFilter f(o); },
              ThrowsMessage<InvalidOptions>(HasSubstr("velocity_gate_probability")));
  o = {};
  o.vertical.accel_noise_psd = kNaN;
  EXPECT_THROW(FlowKalmanFilter f(o), InvalidOptions);
}

}  // namespace
}  // namespace mavis::fusion
