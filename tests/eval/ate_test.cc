#include "mavis/eval/ate.h"

#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/eval/synthetic_trajectory.h"
#include "test_support.h"

namespace mavis::eval {
namespace {

using ::testing::HasSubstr;
using testing::MatrixNear;

// 60 s at 200 Hz: 12001 poses.
const Trajectory& Flight() {
  static const Trajectory flight = MakeFigureEightFlight({});
  return flight;
}

const Sim3d kS_est_ref(0.5, SO3d::RotZ(-2.0) * SO3d::RotX(0.1), Eigen::Vector3d(10.0, -4.0, 2.0));

TEST(Ate, ZeroNoiseGivesZeroError) {
  const Trajectory estimate = PerturbTrajectory(Flight(), {.S_est_ref = kS_est_ref});
  const AteResult result =
      ComputeAte(Flight(), estimate, {.alignment = {.mode = AlignmentMode::kSim3}});
  ASSERT_TRUE(result.ok()) << result.match.reason;
  EXPECT_EQ(result.translation_m.count, Flight().size());
  EXPECT_LT(result.translation_m.max, 1e-9);
  EXPECT_LT(result.rotation_deg.max, 1e-9);
}

TEST(Ate, Sim3RecoversScaleAndRmseMatchesTheNoise) {
  constexpr double kSigma = 0.02;
  const Trajectory estimate = PerturbTrajectory(
      Flight(), {.S_est_ref = kS_est_ref, .position_noise_sigma_m = kSigma, .seed = 5});
  const AteResult result =
      ComputeAte(Flight(), estimate, {.alignment = {.mode = AlignmentMode::kSim3}});
  ASSERT_TRUE(result.ok());
  const Sim3d& S = result.match.alignment.S_ref_est;
  // The noise is drawn in reference metres, so the fit sees sigma / 0.5 in estimate units over
  // a +-4 m curve: scale error ~ 2e-4.
  EXPECT_NEAR(S.scale(), 2.0, 2.0e-3);
  EXPECT_LT((S.rotation() * kS_est_ref.rotation()).angle(), 1e-3);
  EXPECT_THAT((S * kS_est_ref).translation(), MatrixNear(Eigen::Vector3d::Zero(), 2e-3));
  // |n|^2 is sigma^2 chi^2(3): rmse = sigma sqrt(3) with relative spread sqrt(1/(6 N)) ~ 0.4 %
  // at N = 12001; 2 % is five spreads. The mean of a chi(3) is sigma 2 sqrt(2 / pi).
  EXPECT_NEAR(result.translation_m.rmse, kSigma * std::sqrt(3.0), 0.02 * kSigma * std::sqrt(3.0));
  EXPECT_NEAR(result.translation_m.mean, kSigma * 2.0 * std::sqrt(2.0 / std::numbers::pi),
              0.02 * kSigma * 1.6);
  EXPECT_LT(result.rotation_deg.max, 0.1);
}

TEST(Ate, RotationNoiseShowsInTheRotationPart) {
  constexpr double kSigmaRad = 0.01;
  const Trajectory estimate = PerturbTrajectory(
      Flight(), {.S_est_ref = kS_est_ref, .rotation_noise_sigma_rad = kSigmaRad, .seed = 6});
  const AteResult result =
      ComputeAte(Flight(), estimate, {.alignment = {.mode = AlignmentMode::kSim3}});
  ASSERT_TRUE(result.ok());
  EXPECT_LT(result.translation_m.max, 1e-9);
  const double expected_deg = kSigmaRad * std::sqrt(3.0) * 180.0 / std::numbers::pi;
  EXPECT_NEAR(result.rotation_deg.rmse, expected_deg, 0.02 * expected_deg);
}

TEST(Ate, Se3CannotAbsorbAScaleError) {
  const Trajectory estimate = PerturbTrajectory(Flight(), {.S_est_ref = kS_est_ref});
  const AteResult se3 =
      ComputeAte(Flight(), estimate, {.alignment = {.mode = AlignmentMode::kSe3}});
  ASSERT_TRUE(se3.ok());
  EXPECT_GT(se3.translation_m.rmse, 1.0);
}

TEST(Ate, ErrorsAreMeasuredOnEveryAssociatedPose) {
  // The estimate runs at 20 Hz with stamps 2 ms late: each pose pairs with one reference pose.
  Trajectory estimate;
  for (std::size_t k = 0; k < Flight().size(); k += 10) {
    StampedPose pose = Flight()[k];
    pose.t_ns += FromMilliseconds(2);
    pose.T_world_x.translation() += Eigen::Vector3d(0.0, 0.0, 0.1);
    estimate.push_back(pose);
  }
  const AteResult result =
      ComputeAte(Flight(), estimate, {.alignment = {.mode = AlignmentMode::kNone}});
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result.translation_m.count, estimate.size());
  EXPECT_NEAR(result.translation_m.rmse, 0.1, 1e-12);
  EXPECT_NEAR(result.translation_m.std, 0.0, 1e-12);
  EXPECT_EQ(result.t_ns[1], estimate[1].t_ns);
  // Translation alignment takes the offset out.
  const AteResult shifted =
      ComputeAte(Flight(), estimate, {.alignment = {.mode = AlignmentMode::kTranslation}});
  EXPECT_LT(shifted.translation_m.max, 1e-12);
}

TEST(Ate, ReportsMissingMatches) {
  Trajectory late = Flight();
  for (StampedPose& pose : late) pose.t_ns += 3'600 * kNanosecondsPerSecond;
  const AteResult result = ComputeAte(Flight(), late, {});
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.match.status, EvalStatus::kNoMatches);
  EXPECT_THAT(result.match.reason, HasSubstr("no matching timestamps"));
  EXPECT_TRUE(result.translation_errors_m.empty());
  // ... which the right offset repairs.
  EXPECT_TRUE(ComputeAte(Flight(), late, {.association = {.offset_s = -3600.0}}).ok());
}

TEST(Ate, ReportsDegenerateAlignment) {
  Trajectory line;
  for (int i = 0; i < 50; ++i) {
    line.push_back({FromMilliseconds(10 * i), SE3d(SO3d(), Eigen::Vector3d(0.1 * i, 0, 0))});
  }
  const AteResult result = ComputeAte(line, line, {.alignment = {.mode = AlignmentMode::kSim3}});
  EXPECT_EQ(result.match.status, EvalStatus::kAlignmentFailed);
  EXPECT_THAT(result.match.reason, HasSubstr("collinear"));
  EXPECT_STREQ(EvalStatusName(result.match.status), "alignment_failed");
}

}  // namespace
}  // namespace mavis::eval
