// Essential matrix: the five-point solver on exact data (every root a true essential matrix
// through the five points, one of them the truth), Sampson distance, RANSAC with outliers and
// noise, relative pose recovery, determinism and bad input.

#include <array>
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/essential.h"
#include "test_support.h"
#include "two_view_scene.h"

namespace mavis {
namespace {

using testing::DirectionErrorDeg;
using ::testing::HasSubstr;
using testing::kFocalPx;
using testing::MakeGeneralScene;
using testing::RandomSmallMotion;
using testing::RotationErrorDeg;
using testing::TwoViewScene;

double DistanceUpToSign(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  const Eigen::Matrix3d a = A / A.norm(), b = B / B.norm();
  return std::min((a - b).norm(), (a + b).norm());
}

TEST(EssentialFivePoint, EveryRootIsAnExactEssentialMatrixAndOneIsTheTruth) {
  Rng rng(/*seed=*/11);
  int total_roots = 0;
  for (int trial = 0; trial < 200; ++trial) {
    TwoViewScene scene;
    // Random poses of any rotation: only the geometry matters, not the image bounds; a pose
    // that sees too few points in front of both cameras is drawn again.
    while (scene.x1.size() < 5) {
      scene = TwoViewScene();
      scene.T_2_1 = trial % 2 == 0 ? testing::RandomPose(rng, 1.0) : RandomSmallMotion(rng, 0.3);
      for (int attempt = 0; attempt < 100 && scene.x1.size() < 5; ++attempt) {
        const Eigen::Vector3d X1(rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(2, 6));
        const Eigen::Vector3d X2 = scene.T_2_1 * X1;
        if (X2.z() < 0.5) continue;
        scene.x1.push_back(X1.hnormalized());
        scene.x2.push_back(X2.hnormalized());
      }
    }
    const std::vector<Eigen::Matrix3d> roots = EssentialFivePoint(scene.x1, scene.x2);
    ASSERT_FALSE(roots.empty()) << trial;
    ASSERT_LE(roots.size(), 10u);
    total_roots += static_cast<int>(roots.size());
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Matrix3d& E : roots) {
      EXPECT_NEAR(E.norm(), 1.0, 1e-12);
      for (int i = 0; i < 5; ++i) {
        EXPECT_NEAR(scene.x2[i].homogeneous().dot(E * scene.x1[i].homogeneous()), 0.0, 1e-8)
            << trial;
      }
      EXPECT_NEAR(E.determinant(), 0.0, 1e-8) << trial;
      const Eigen::Matrix3d trace_constraint =
          2.0 * E * E.transpose() * E - (E * E.transpose()).trace() * E;
      EXPECT_LT(trace_constraint.norm(), 1e-8) << trial;
      best = std::min(best, DistanceUpToSign(E, scene.E()));
    }
    EXPECT_LT(best, 1e-8) << "trial " << trial << ", " << roots.size() << " roots";
  }
  // Real roots come in even number up to 10; the mean is a sanity check on the solver.
  EXPECT_GT(total_roots, 2 * 200);
}

TEST(EssentialFivePoint, DegenerateInputGivesNoRootsAndWrongCountIsABug) {
  const std::vector<Eigen::Vector2d> same(5, Eigen::Vector2d(0.1, 0.2));
  EXPECT_TRUE(EssentialFivePoint(same, same).empty());
  const std::vector<Eigen::Vector2d> four(4, Eigen::Vector2d::Zero());
  EXPECT_THROW(EssentialFivePoint(four, four), std::logic_error);
  std::vector<Eigen::Vector2d> nan = {{0, 0}, {0.1, 0}, {0, 0.1}, {0.2, 0.1}, {0.1, 0.3}};
  nan[2].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(EssentialFivePoint(nan, nan).empty());
}

TEST(SampsonDistance, IsZeroOnTheConstraintAndFirstOrderGeometricOffIt) {
  Rng rng(/*seed=*/12);
  const TwoViewScene scene = MakeGeneralScene(rng, 50, RandomSmallMotion(rng, 0.5));
  const Eigen::Matrix3d E = scene.E();
  for (size_t i = 0; i < scene.x1.size(); ++i) {
    EXPECT_NEAR(SampsonDistanceSquared(E, scene.x1[i], scene.x2[i]), 0.0, 1e-24);
    // Moving x2 by delta along the epipolar line's normal: the distance is about |delta| / 1
    // shared between both images' gradients, so between delta^2 / 2 and delta^2.
    const Eigen::Vector3d line = E * scene.x1[i].homogeneous();
    const Eigen::Vector2d normal = line.head<2>().normalized();
    const double delta = 2.0 / kFocalPx;
    const double d2 = SampsonDistanceSquared(E, scene.x1[i], scene.x2[i] + delta * normal);
    EXPECT_LE(d2, delta * delta * 1.0001);
    EXPECT_GE(d2, 0.2 * delta * delta);
  }
}

TEST(EstimateEssential, RecoversThePoseWith40PercentOutliersAt1Px) {
  Rng rng(/*seed=*/13);
  for (int trial = 0; trial < 10; ++trial) {
    TwoViewScene scene = MakeGeneralScene(rng, 300, RandomSmallMotion(rng, 0.5));
    const std::vector<char> outlier = testing::Corrupt(rng, &scene, 1.0, 0.4);
    EssentialOptions options;
    options.max_error_px = 2.0;
    options.ransac.seed = 100 + trial;
    const EssentialResult result = EstimateEssential(scene.x1, scene.x2, options);
    ASSERT_TRUE(result.success) << result.message;
    int kept_in = 0, kept_out = 0, num_in = 0;
    for (size_t i = 0; i < outlier.size(); ++i) {
      num_in += !outlier[i];
      if (result.inlier_mask[i]) (outlier[i] ? kept_out : kept_in)++;
    }
    // A 2 px bound at 1 px per image keeps ~85 % of the inliers (Sampson ~ chi with 1 dof of
    // sigma sqrt(2)); random outliers land within 2 px of their epipolar line a few % of times.
    EXPECT_GE(kept_in, 0.8 * num_in) << trial;
    EXPECT_LE(kept_out, 0.12 * (300 - num_in)) << trial;
    const RelativePose pose =
        RecoverRelativePose(result.model, scene.x1, scene.x2, result.inlier_mask);
    ASSERT_TRUE(pose.success);
    // The refined E is at least as consistent with its inliers as the truth (an optimum of
    // the Sampson cost, not just a consensus).
    double cost = 0.0, true_cost = 0.0;
    for (size_t i = 0; i < outlier.size(); ++i) {
      if (!result.inlier_mask[i]) continue;
      cost += SampsonDistanceSquared(result.model, scene.x1[i], scene.x2[i]);
      true_cost += SampsonDistanceSquared(scene.E(), scene.x1[i], scene.x2[i]);
    }
    EXPECT_LE(cost, true_cost) << trial;
    EXPECT_GE(pose.num_in_front, 0.95 * result.num_inliers);
    // Measured over these 10 trials: rotation 0.05-0.33 deg, direction 0.07-1.3 deg.
    EXPECT_LT(RotationErrorDeg(pose.T_2_1.rotation(), scene.T_2_1.rotation()), 0.5) << trial;
    EXPECT_LT(DirectionErrorDeg(pose.T_2_1.translation(), scene.T_2_1.translation()), 2.5) << trial;
    EXPECT_NEAR(pose.T_2_1.translation().norm(), 1.0, 1e-12);
  }
}

TEST(EstimateEssential, IsDeterministicForASeedAndStableAcrossSeeds) {
  Rng rng(/*seed=*/14);
  TwoViewScene scene = MakeGeneralScene(rng, 200, RandomSmallMotion(rng, 0.5));
  testing::Corrupt(rng, &scene, 0.5, 0.3);
  EssentialOptions options;
  options.ransac.seed = 5;
  const EssentialResult a = EstimateEssential(scene.x1, scene.x2, options);
  const EssentialResult b = EstimateEssential(scene.x1, scene.x2, options);
  ASSERT_TRUE(a.success);
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
  EXPECT_EQ(a.num_iterations, b.num_iterations);
  options.ransac.seed = 6;
  const EssentialResult c = EstimateEssential(scene.x1, scene.x2, options);
  ASSERT_TRUE(c.success);
  EXPECT_LT(DistanceUpToSign(a.model, c.model), 1e-2);
}

TEST(EstimateEssential, ReportsBadInput) {
  const std::vector<Eigen::Vector2d> four(4, Eigen::Vector2d::Zero());
  const EssentialResult few = EstimateEssential(four, four, {});
  EXPECT_FALSE(few.success);
  EXPECT_THAT(few.message, HasSubstr("4 correspondences, need 5"));
  Rng rng(/*seed=*/15);
  TwoViewScene scene = MakeGeneralScene(rng, 20, RandomSmallMotion(rng, 0.5));
  scene.x2[7].y() = std::numeric_limits<double>::quiet_NaN();
  const EssentialResult nan = EstimateEssential(scene.x1, scene.x2, {});
  EXPECT_FALSE(nan.success);
  EXPECT_THAT(nan.message, HasSubstr("correspondence 7 is not finite"));
  EXPECT_THAT([&] { EstimateEssential(scene.x1, scene.x2, {.max_error_px = -1.0}); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("max_error_px")));
}

TEST(RecoverRelativePose, PicksTheDecompositionWithPointsInFront) {
  Rng rng(/*seed=*/16);
  for (int trial = 0; trial < 20; ++trial) {
    const TwoViewScene scene = MakeGeneralScene(rng, 40, RandomSmallMotion(rng, 0.4));
    // Any scale and sign of E.
    const Eigen::Matrix3d E = (trial % 2 ? -3.0 : 0.5) * scene.E();
    const RelativePose pose = RecoverRelativePose(E, scene.x1, scene.x2, {});
    ASSERT_TRUE(pose.success);
    EXPECT_EQ(pose.num_in_front, 40);
    EXPECT_THAT(pose.T_2_1.rotation().matrix(),
                testing::MatrixNear(scene.T_2_1.rotation().matrix(), 1e-9));
    EXPECT_THAT(pose.T_2_1.translation(),
                testing::MatrixNear(scene.T_2_1.translation().normalized(), 1e-9));
  }
}

}  // namespace
}  // namespace mavis
