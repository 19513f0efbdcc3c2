#include "mavis/eval/rpe.h"

#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/eval/synthetic_trajectory.h"

namespace mavis::eval {
namespace {

using ::testing::DoubleNear;
using ::testing::Each;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Pair;

constexpr double kDeg = std::numbers::pi / 180.0;

// Poses every 100 ms moving along x by step_m per pose, yawing by yaw_step_rad per pose.
Trajectory Line(int count, double step_m, double yaw_step_rad = 0.0) {
  Trajectory trajectory;
  for (int i = 0; i < count; ++i) {
    trajectory.push_back({FromMilliseconds(100 * i),
                          SE3d(SO3d::RotZ(i * yaw_step_rad), Eigen::Vector3d(i * step_m, 0, 0))});
  }
  return trajectory;
}

RpeOptions Frames(double delta) {
  RpeOptions options;
  options.delta = delta;
  return options;
}

RpeOptions Metres(double delta, bool from_reference = false) {
  RpeOptions options;
  options.delta = delta;
  options.delta_unit = DeltaUnit::kMeters;
  options.pairs_from_reference = from_reference;
  return options;
}

TEST(Rpe, FrameDeltaOfAScaleErrorGrowsWithDelta) {
  const Trajectory reference = Line(10, 1.0);
  const Trajectory estimate = Line(10, 1.1);
  RpeResult result = ComputeRpe(reference, estimate, Frames(1));
  ASSERT_TRUE(result.ok()) << result.match.reason;
  EXPECT_EQ(result.pairs.size(), 9u);
  EXPECT_THAT(result.translation_errors_m, Each(DoubleNear(0.1, 1e-12)));
  EXPECT_THAT(result.rotation_errors_deg, Each(DoubleNear(0.0, 1e-12)));

  result = ComputeRpe(reference, estimate, Frames(3));
  EXPECT_THAT(result.pairs, ElementsAre(Pair(0, 3), Pair(3, 6), Pair(6, 9)));
  EXPECT_THAT(result.translation_errors_m, Each(DoubleNear(0.3, 1e-12)));
  EXPECT_EQ(result.t_ns[0], FromMilliseconds(300));
}

TEST(Rpe, MetreDeltaWalksThePathOfTheEstimateAsEvoDoes) {
  const Trajectory reference = Line(12, 1.0);
  const Trajectory estimate = Line(12, 1.1);
  // Path on the estimate: 1.1, 2.2 >= 2.1 at pose 2, restart; 2.2 again at pose 4, ...
  RpeResult result = ComputeRpe(reference, estimate, Metres(2.1));
  ASSERT_TRUE(result.ok());
  EXPECT_THAT(result.pairs, ElementsAre(Pair(2, 4), Pair(4, 6), Pair(6, 8), Pair(8, 10)));
  EXPECT_THAT(result.translation_errors_m, Each(DoubleNear(0.2, 1e-12)));
  // On the reference the path reaches 2.1 only at pose 3 (3.0 m).
  result = ComputeRpe(reference, estimate, Metres(2.1, /*from_reference=*/true));
  EXPECT_THAT(result.pairs, ElementsAre(Pair(3, 6), Pair(6, 9)));
  EXPECT_THAT(result.translation_errors_m, Each(DoubleNear(0.3, 1e-12)));
}

TEST(Rpe, RotationErrorOfAYawRateError) {
  // Standing still, the estimate yaws 1 deg per pose more than the reference.
  const Trajectory reference = Line(20, 0.0, 2.0 * kDeg);
  const Trajectory estimate = Line(20, 0.0, 3.0 * kDeg);
  RpeResult result = ComputeRpe(reference, estimate, Frames(1));
  ASSERT_TRUE(result.ok());
  EXPECT_THAT(result.rotation_errors_deg, Each(DoubleNear(1.0, 1e-9)));
  EXPECT_THAT(result.translation_errors_m, Each(DoubleNear(0.0, 1e-12)));
  result = ComputeRpe(reference, estimate, Frames(5));
  EXPECT_THAT(result.rotation_errors_deg, Each(DoubleNear(5.0, 1e-9)));
  EXPECT_NEAR(result.rotation_deg.rmse, 5.0, 1e-9);
}

TEST(Rpe, ConstantOdometryBiasIsTheErrorOfEveryStep) {
  // P_k+1 = P_k (Q_k^-1 Q_k+1) B: every one-step relative pose is off by exactly B.
  const Trajectory reference = MakeFigureEightFlight({.duration_s = 10.0, .rate_hz = 20.0});
  const SE3d B(SO3d::Exp(Eigen::Vector3d(0.01, -0.02, 0.005)), Eigen::Vector3d(0.03, 0.0, -0.04));
  Trajectory estimate = {reference[0]};
  for (std::size_t k = 1; k < reference.size(); ++k) {
    const SE3d step = reference[k - 1].T_world_x.inverse() * reference[k].T_world_x;
    estimate.push_back({reference[k].t_ns, estimate.back().T_world_x * step * B});
  }
  const RpeResult result = ComputeRpe(reference, estimate, Frames(1));
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result.pairs.size(), reference.size() - 1);
  EXPECT_THAT(result.translation_errors_m, Each(DoubleNear(0.05, 1e-9)));
  const double angle_deg = B.rotation().angle() / kDeg;
  EXPECT_THAT(result.rotation_errors_deg, Each(DoubleNear(angle_deg, 1e-9)));
  EXPECT_NEAR(result.translation_m.std, 0.0, 1e-9);
}

TEST(Rpe, Se3AlignmentDoesNotChangeIt) {
  const Trajectory reference = MakeFigureEightFlight({.duration_s = 10.0, .rate_hz = 50.0});
  const Trajectory estimate = PerturbTrajectory(
      reference, {.S_est_ref = Sim3d(1.0, SO3d::RotZ(2.0), Eigen::Vector3d(1, 2, 3)),
                  .position_noise_sigma_m = 0.01,
                  .seed = 2});
  RpeOptions aligned = Frames(5);
  aligned.alignment.mode = AlignmentMode::kSe3;
  const RpeResult a = ComputeRpe(reference, estimate, Frames(5));
  const RpeResult b = ComputeRpe(reference, estimate, aligned);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NEAR(a.translation_m.rmse, b.translation_m.rmse, 1e-12);
  EXPECT_GT(a.translation_m.rmse, 0.005);
}

TEST(Rpe, ReportsADeltaLongerThanThePath) {
  const RpeResult result = ComputeRpe(Line(10, 1.0), Line(10, 1.0), Metres(20.0));
  EXPECT_EQ(result.match.status, EvalStatus::kNoPairs);
  EXPECT_THAT(result.match.reason, HasSubstr("delta = 20 m gives no pose pairs"));
}

TEST(Rpe, RejectsBadDeltas) {
  EXPECT_THAT([] { ComputeRpe({}, {}, Frames(1.5)); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("whole number")));
  EXPECT_THAT([] { ComputeRpe({}, {}, Metres(0.0)); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("delta = 0")));
}

TEST(DeltaUnit, ParsesEvoNames) {
  EXPECT_EQ(ParseDeltaUnit("f"), DeltaUnit::kFrames);
  EXPECT_EQ(ParseDeltaUnit("frames"), DeltaUnit::kFrames);
  EXPECT_EQ(ParseDeltaUnit("m"), DeltaUnit::kMeters);
  EXPECT_THROW(ParseDeltaUnit("deg"), UserError);
}

}  // namespace
}  // namespace mavis::eval
