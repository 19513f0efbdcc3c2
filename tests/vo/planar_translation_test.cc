// The metric translation over a known plane: exact recovery by the point and the homography
// solvers, first-order behaviour of the differential-flow solver, off-plane residuals, the
// covariance against Monte Carlo, and the conditioning measure.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/vo/planar_translation.h"
#include "plane_scene.h"
#include "test_support.h"

namespace mavis::vo {
namespace {

using mavis::testing::MatrixNear;
using testing::kSceneFocalPx;
using testing::MakePlaneScene;
using testing::PlaneScene;

TEST(PlanarTranslation, PointAndHomographySolversAreExactOnExactData) {
  Rng rng(/*seed=*/11);
  for (int trial = 0; trial < 20; ++trial) {
    const PlaneScene scene = MakePlaneScene(
        rng, 30, rng.Gaussian3(0.3), rng.Gaussian3(0.2),
        Eigen::Vector3d(rng.Gaussian(0, 0.3), rng.Gaussian(0, 0.3), 1.0), rng.Uniform(0.3, 4.0));
    const TranslationEstimate points = SolvePlanarTranslation(scene.x1, scene.x2, scene.prior);
    ASSERT_TRUE(points.success) << points.message;
    EXPECT_THAT(points.t_c2_c1, MatrixNear(scene.t, 1e-9)) << trial;
    EXPECT_LT(points.rms_residual, 1e-12);
    EXPECT_EQ(points.num_points, 30);
    const TranslationEstimate entries =
        TranslationFromHomography(3.7 * scene.H(), scene.x1, scene.x2, scene.prior);
    ASSERT_TRUE(entries.success);
    EXPECT_THAT(entries.t_c2_c1, MatrixNear(scene.t, 1e-9)) << "any scale of H";
  }
}

TEST(PlanarTranslation, DifferentialFlowIsExactParallelToTheImageAndFirstOrderOtherwise) {
  Rng rng(/*seed=*/12);
  const Eigen::Vector3d rotation(0.05, -0.08, 0.1);
  const PlaneScene sideways = MakePlaneScene(rng, 40, Eigen::Vector3d(0.03, -0.02, 0.0), rotation);
  const TranslationEstimate exact = SolveDifferentialFlow(sideways.x1, sideways.x2, sideways.prior);
  ASSERT_TRUE(exact.success);
  EXPECT_THAT(exact.t_c2_c1, MatrixNear(sideways.t, 1e-12));
  // Along the optical axis the linearisation errs by O(t_z / d) relatively.
  const Eigen::Vector3d t(0.02, 0.01, 0.015);
  const PlaneScene forward = MakePlaneScene(rng, 40, t, rotation);
  const TranslationEstimate approx = SolveDifferentialFlow(forward.x1, forward.x2, forward.prior);
  ASSERT_TRUE(approx.success);
  const double error = (approx.t_c2_c1 - t).norm() / t.norm();
  EXPECT_GT(error, 1e-6);
  EXPECT_LT(error, 3.0 * t.z() / forward.prior.d_m);
}

TEST(PlanarTranslation, ResidualsSingleOutPointsOffThePlane) {
  Rng rng(/*seed=*/13);
  PlaneScene scene =
      MakePlaneScene(rng, 20, Eigen::Vector3d(0.1, 0.05, 0.0), Eigen::Vector3d::Zero());
  // Point 0 sits 30 cm above the plane: its image moves more.
  const Eigen::Vector3d ray = scene.x1[0].homogeneous();
  const Eigen::Vector3d X1 = ray * (scene.prior.d_m - 0.3) / scene.prior.n_c1.dot(ray);
  scene.x2[0] = (scene.prior.R_c2_c1 * X1 + scene.t).hnormalized();
  std::vector<char> use(20, 1);
  use[0] = 0;
  const TranslationEstimate estimate = SolvePlanarTranslation(scene.x1, scene.x2, scene.prior, use);
  ASSERT_TRUE(estimate.success);
  EXPECT_THAT(estimate.t_c2_c1, MatrixNear(scene.t, 1e-9));
  EXPECT_GT(estimate.residuals[0] * kSceneFocalPx, 5.0);
  for (int i = 1; i < 20; ++i) EXPECT_LT(estimate.residuals[i], 1e-12);
  EXPECT_EQ(estimate.num_points, 19);
}

TEST(PlanarTranslation, IgnoresRaysThatMissThePlane) {
  PlaneMotionPrior prior;
  prior.n_c1 = Eigen::Vector3d(0, 1, 0);  // a wall below the camera: rays with y <= 0 miss
  prior.d_m = 1.0;
  std::vector<Eigen::Vector2d> x1 = {{0.1, -0.2}, {0.1, 0.3}, {-0.2, 0.4}, {0.3, 0.5}, {0.0, 0.2}};
  const Eigen::Vector3d t(0.05, 0.0, 0.02);
  std::vector<Eigen::Vector2d> x2;
  for (const auto& x : x1) {
    const Eigen::Vector3d ray = x.homogeneous();
    x2.push_back((ray / std::max(1e-9, ray.y()) + t).hnormalized());
  }
  const TranslationEstimate estimate = SolvePlanarTranslation(x1, x2, prior);
  ASSERT_TRUE(estimate.success) << estimate.message;
  EXPECT_EQ(estimate.num_points, 4);
  EXPECT_TRUE(std::isinf(estimate.residuals[0]));
  EXPECT_THAT(estimate.t_c2_c1, MatrixNear(t, 1e-9));
}

TEST(PlanarTranslation, CovarianceMatchesMonteCarlo) {
  Rng rng(/*seed=*/14);
  const PlaneScene clean = MakePlaneScene(rng, 100, Eigen::Vector3d(0.05, -0.03, 0.01),
                                          Eigen::Vector3d(0.02, 0.01, 0.0));
  constexpr double kSigma = 1.0 / kSceneFocalPx;
  constexpr int kTrials = 300;
  Eigen::Matrix3d empirical = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d predicted = Eigen::Matrix3d::Zero();
  for (int trial = 0; trial < kTrials; ++trial) {
    std::vector<Eigen::Vector2d> x2 = clean.x2;
    for (auto& x : x2) x += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) * kSigma;
    const TranslationEstimate e = SolvePlanarTranslation(clean.x1, x2, clean.prior);
    const Eigen::Vector3d d = e.t_c2_c1 - clean.t;
    empirical += d * d.transpose() / kTrials;
    predicted += e.cov_t / kTrials;
    EXPECT_NEAR(e.rms_residual / kSigma, std::sqrt(2.0), 0.35);  // norm of 2D noise
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(empirical(i, i) / predicted(i, i), 1.0, 0.25) << "axis " << i;
  }
}

TEST(PlanarTranslation, ConditioningSeesTextureAlongALine) {
  Rng rng(/*seed=*/15);
  const PlaneScene spread = MakePlaneScene(rng, 50, Eigen::Vector3d(0.05, 0.02, 0),
                                           Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  const TranslationEstimate good = SolvePlanarTranslation(spread.x1, spread.x2, spread.prior);
  EXPECT_GT(good.plane_conditioning, 0.9);
  // All points on one image row: the spread along the row still separates sideways motion
  // from motion along the axis, so both in-plane directions stay well determined...
  std::vector<Eigen::Vector2d> x1, x2;
  for (int i = 0; i < 30; ++i) {
    x1.emplace_back(-0.5 + i / 30.0, 0.1);
    x2.push_back(x1.back() + Eigen::Vector2d(0.05, 0.02));
  }
  PlaneMotionPrior prior;
  const TranslationEstimate line = SolvePlanarTranslation(x1, x2, prior);
  ASSERT_TRUE(line.success);
  EXPECT_GT(line.plane_conditioning, 0.9);
  // ... unlike a single cluster, where sideways motion and motion along the axis look alike.
  std::vector<Eigen::Vector2d> c1, c2;
  for (int i = 0; i < 10; ++i) {
    c1.emplace_back(0.3 + 1e-4 * i, 0.2 - 1e-4 * (i % 3));
    c2.push_back(c1.back() + Eigen::Vector2d(0.05, 0.02));
  }
  const TranslationEstimate cluster = SolvePlanarTranslation(c1, c2, prior);
  if (cluster.success) {
    EXPECT_LT(cluster.plane_conditioning, 0.2);
  }
}

}  // namespace
}  // namespace mavis::vo
