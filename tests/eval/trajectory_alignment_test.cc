#include "mavis/eval/trajectory_alignment.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/eval/synthetic_trajectory.h"
#include "test_support.h"

namespace mavis::eval {
namespace {

using ::testing::HasSubstr;
using testing::MatrixNear;
using testing::PoseNear;

Trajectory ShortFlight() {
  SyntheticFlightOptions options;
  options.duration_s = 20.0;
  options.rate_hz = 50.0;
  return MakeFigureEightFlight(options);
}

const Sim3d kS_est_ref(0.4, SO3d::RotZ(1.0) * SO3d::RotY(0.2), Eigen::Vector3d(-3.0, 5.0, 0.5));

TEST(AlignTrajectory, Sim3RecoversTheInverseOffsetExactly) {
  const Trajectory reference = ShortFlight();
  const Trajectory estimate = PerturbTrajectory(reference, {.S_est_ref = kS_est_ref});
  const TrajectoryAlignment alignment =
      AlignTrajectory(reference, estimate, {.mode = AlignmentMode::kSim3});
  ASSERT_TRUE(alignment.ok) << alignment.reason;
  EXPECT_EQ(alignment.num_poses_used, static_cast<int>(reference.size()));
  EXPECT_NEAR(alignment.S_ref_est.scale(), 1.0 / 0.4, 1e-12);
  EXPECT_THAT(alignment.S_ref_est.matrix(), MatrixNear(kS_est_ref.inverse().matrix(), 1e-10));
}

TEST(AlignTrajectory, Se3KeepsUnitScale) {
  const Trajectory reference = ShortFlight();
  const Sim3d rigid(1.0, kS_est_ref.rotation(), kS_est_ref.translation());
  const Trajectory estimate = PerturbTrajectory(reference, {.S_est_ref = rigid});
  const TrajectoryAlignment alignment =
      AlignTrajectory(reference, estimate, {.mode = AlignmentMode::kSe3});
  ASSERT_TRUE(alignment.ok);
  EXPECT_EQ(alignment.S_ref_est.scale(), 1.0);
  EXPECT_THAT(alignment.S_ref_est.matrix(), MatrixNear(rigid.inverse().matrix(), 1e-10));
}

TEST(AlignTrajectory, FirstNPosesAloneDecideTheFit) {
  const Trajectory reference = ShortFlight();
  Trajectory estimate = PerturbTrajectory(reference, {.S_est_ref = kS_est_ref});
  // Spoil everything after pose 100: a fit on all poses would notice, one on the first 100 not.
  for (std::size_t k = 100; k < estimate.size(); ++k) {
    estimate[k].T_world_x.translation() += Eigen::Vector3d(0.0, 0.0, 3.0);
  }
  const TrajectoryAlignment first =
      AlignTrajectory(reference, estimate, {.mode = AlignmentMode::kSim3, .num_poses = 100});
  ASSERT_TRUE(first.ok);
  EXPECT_EQ(first.num_poses_used, 100);
  EXPECT_THAT(first.S_ref_est.matrix(), MatrixNear(kS_est_ref.inverse().matrix(), 1e-10));
  const TrajectoryAlignment all =
      AlignTrajectory(reference, estimate, {.mode = AlignmentMode::kSim3});
  EXPECT_GT((all.S_ref_est.matrix() - kS_est_ref.inverse().matrix()).cwiseAbs().maxCoeff(), 0.1);
  // More poses than there are: all of them, as evo's slicing does.
  EXPECT_EQ(AlignTrajectory(reference, estimate, {.num_poses = 100000}).num_poses_used,
            static_cast<int>(reference.size()));
}

TEST(AlignTrajectory, ScaleModeAppliesOnlyTheScale) {
  const Trajectory reference = ShortFlight();
  const Trajectory estimate = PerturbTrajectory(reference, {.S_est_ref = kS_est_ref});
  const TrajectoryAlignment alignment =
      AlignTrajectory(reference, estimate, {.mode = AlignmentMode::kScale});
  ASSERT_TRUE(alignment.ok);
  EXPECT_NEAR(alignment.S_ref_est.scale(), 2.5, 1e-12);
  EXPECT_EQ(alignment.S_ref_est.rotation().angle(), 0.0);
  EXPECT_EQ(alignment.S_ref_est.translation(), Eigen::Vector3d::Zero());
}

TEST(AlignTrajectory, OriginMakesTheFirstPosesCoincide) {
  const Trajectory reference = ShortFlight();
  const Sim3d rigid(1.0, kS_est_ref.rotation(), kS_est_ref.translation());
  const Trajectory estimate =
      PerturbTrajectory(reference, {.S_est_ref = rigid, .position_noise_sigma_m = 0.05, .seed = 3});
  const TrajectoryAlignment alignment =
      AlignTrajectory(reference, estimate, {.mode = AlignmentMode::kOrigin});
  ASSERT_TRUE(alignment.ok);
  const Trajectory aligned = TransformTrajectory(alignment.S_ref_est, estimate);
  EXPECT_THAT(aligned[0].T_world_x, PoseNear(reference[0].T_world_x, 1e-12));
  EXPECT_EQ(alignment.num_poses_used, 1);
}

TEST(AlignTrajectory, TranslationIsTheMeanOffset) {
  const Trajectory reference = ShortFlight();
  const Eigen::Vector3d shift(1.0, 2.0, -0.5);
  const Trajectory estimate =
      PerturbTrajectory(reference, {.S_est_ref = Sim3d(1.0, SO3d(), shift)});
  const TrajectoryAlignment alignment =
      AlignTrajectory(reference, estimate, {.mode = AlignmentMode::kTranslation});
  ASSERT_TRUE(alignment.ok);
  EXPECT_EQ(alignment.S_ref_est.rotation().angle(), 0.0);
  EXPECT_THAT(alignment.S_ref_est.translation(), MatrixNear(-shift, 1e-12));
}

TEST(AlignTrajectory, NoneIsTheIdentity) {
  const Trajectory reference = ShortFlight();
  const TrajectoryAlignment alignment =
      AlignTrajectory(reference, reference, {.mode = AlignmentMode::kNone});
  EXPECT_TRUE(alignment.ok);
  EXPECT_THAT(alignment.S_ref_est.matrix(), MatrixNear(Eigen::Matrix4d::Identity(), 0.0));
}

TEST(AlignTrajectory, ReportsDegenerateUmeyama) {
  Trajectory line;
  for (int i = 0; i < 10; ++i) line.push_back({i, SE3d(SO3d(), Eigen::Vector3d(i, 0, 0))});
  const TrajectoryAlignment alignment = AlignTrajectory(line, line, {.mode = AlignmentMode::kSe3});
  EXPECT_FALSE(alignment.ok);
  EXPECT_THAT(alignment.reason, HasSubstr("collinear"));
  const TrajectoryAlignment two =
      AlignTrajectory(line, line, {.mode = AlignmentMode::kSim3, .num_poses = 2});
  EXPECT_THAT(two.reason, HasSubstr("2 point pairs, need at least 3"));
}

TEST(AlignTrajectory, RejectsZeroPoses) {
  EXPECT_THAT([] { AlignTrajectory({}, {}, {.num_poses = 0}); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("num_poses = 0")));
}

TEST(AlignmentMode, NamesRoundTripAndUnknownNamesAreUserErrors) {
  for (const AlignmentMode mode :
       {AlignmentMode::kNone, AlignmentMode::kSe3, AlignmentMode::kSim3, AlignmentMode::kScale,
        AlignmentMode::kOrigin, AlignmentMode::kTranslation}) {
    EXPECT_EQ(ParseAlignmentMode(AlignmentModeName(mode)), mode);
  }
  EXPECT_THAT([] { ParseAlignmentMode("umeyama"); },
              ::testing::ThrowsMessage<UserError>(HasSubstr("unknown alignment 'umeyama'")));
}

}  // namespace
}  // namespace mavis::eval
