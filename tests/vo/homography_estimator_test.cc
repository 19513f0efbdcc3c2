// HomographyEstimator: normalised DLT and RANSAC on synthetic planes with known R, t, n, d;
// exact data, noise with 30 % outliers, the symmetric-transfer Jacobian, determinism and
// degenerate input.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/vo/homography_estimator.h"
#include "mavis/vo/planar_translation.h"
#include "plane_scene.h"
#include "test_support.h"

namespace mavis::vo {
namespace {

using mavis::testing::MatrixNear;
using mavis::testing::NumericJacobian;
using ::testing::HasSubstr;
using testing::kSceneFocalPx;
using testing::MakePlaneScene;
using testing::PlaneScene;
using ::testing::ThrowsMessage;

Eigen::Matrix3d Normalised(const Eigen::Matrix3d& H) {
  Eigen::Matrix3d out = H / H.norm();
  return out(2, 2) < 0 ? Eigen::Matrix3d(-out) : out;
}

// RMS distance (px) between where two homographies send a grid of image points.
double TransferDifferencePx(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  double sum2 = 0.0;
  int n = 0;
  for (double u = 0; u <= 640; u += 80) {
    for (double v = 0; v <= 480; v += 80) {
      const Eigen::Vector3d x((u - 320) / kSceneFocalPx, (v - 240) / kSceneFocalPx, 1.0);
      sum2 += ((A * x).hnormalized() - (B * x).hnormalized()).squaredNorm();
      ++n;
    }
  }
  return kSceneFocalPx * std::sqrt(sum2 / n);
}

TEST(HomographyDlt, RecoversTheHomographyOfExactPoints) {
  Rng rng(/*seed=*/1);
  for (int trial = 0; trial < 20; ++trial) {
    const PlaneScene scene = MakePlaneScene(rng, 4 + trial, rng.Gaussian3(0.2), rng.Gaussian3(0.1));
    Eigen::Matrix3d H;
    ASSERT_TRUE(HomographyDlt(scene.x1, scene.x2, &H)) << trial;
    EXPECT_THAT(H, MatrixNear(Normalised(scene.H()), 1e-10)) << trial;
  }
}

TEST(HomographyDlt, RefusesDegeneratePoints) {
  std::vector<Eigen::Vector2d> line, image;
  for (int i = 0; i < 8; ++i) {
    line.emplace_back(0.1 * i, 0.05 * i);
    image.emplace_back(0.1 * i + 0.01, 0.05 * i);
  }
  Eigen::Matrix3d H;
  EXPECT_FALSE(HomographyDlt(line, image, &H));
  EXPECT_FALSE(HomographyDlt(std::span(line).first(3), std::span(image).first(3), &H));
}

TEST(SymmetricTransferResiduals, JacobianMatchesNumericDifferences) {
  Rng rng(/*seed=*/2);
  const PlaneScene scene =
      MakePlaneScene(rng, 5, Eigen::Vector3d(0.2, -0.1, 0.15), Eigen::Vector3d(0.05, 0.1, -0.2));
  const Eigen::Matrix3d H = scene.H();
  for (size_t i = 0; i < scene.x1.size(); ++i) {
    // Off the exact correspondence so that both residuals are non-zero.
    const Eigen::Vector2d x2 = scene.x2[i] + Eigen::Vector2d(0.01, -0.02);
    Eigen::Vector4d r;
    Eigen::Matrix<double, 4, 9> J;
    ASSERT_TRUE(SymmetricTransferResiduals(H, scene.x1[i], x2, &r, &J));
    auto f = [&](const Eigen::VectorXd& h) {
      Eigen::Matrix3d M;
      M << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
      Eigen::Vector4d out;
      SymmetricTransferResiduals(M, scene.x1[i], x2, &out);
      return Eigen::VectorXd(out);
    };
    Eigen::VectorXd h(9);
    h << H(0, 0), H(0, 1), H(0, 2), H(1, 0), H(1, 1), H(1, 2), H(2, 0), H(2, 1), H(2, 2);
    EXPECT_THAT(J, MatrixNear(NumericJacobian(f, h), 1e-7)) << i;
    EXPECT_NEAR(r.head<2>().norm(), 0.01 * std::sqrt(5.0), 1e-12);
  }
}

TEST(HomographyEstimator, KeepsEveryExactPointAndRecoversTranslationTo1e9) {
  Rng rng(/*seed=*/3);
  for (int trial = 0; trial < 10; ++trial) {
    const PlaneScene scene = MakePlaneScene(rng, 100, rng.Gaussian3(0.2), rng.Gaussian3(0.1));
    const HomographyEstimator estimator({.inlier_threshold = 1.0 / kSceneFocalPx});
    const HomographyResult result = estimator.Estimate(scene.x1, scene.x2);
    ASSERT_TRUE(result.success) << result.message;
    EXPECT_EQ(result.num_inliers, 100);
    EXPECT_LE(result.num_iterations, 10) << "all inliers: the adaptive stop comes at once";
    EXPECT_THAT(result.H, MatrixNear(Normalised(scene.H()), 1e-10));
    EXPECT_LT(result.rms_error, 1e-12);
    // The metric translation with the known R, n and d, by both solvers.
    const TranslationEstimate points =
        SolvePlanarTranslation(scene.x1, scene.x2, scene.prior, result.inlier_mask);
    ASSERT_TRUE(points.success) << points.message;
    EXPECT_THAT(points.t_c2_c1, MatrixNear(scene.t, 1e-9));
    const TranslationEstimate entries =
        TranslationFromHomography(result.H, scene.x1, scene.x2, scene.prior);
    ASSERT_TRUE(entries.success) << entries.message;
    EXPECT_THAT(entries.t_c2_c1, MatrixNear(scene.t, 1e-9));
  }
}

TEST(HomographyEstimator, FindsThePlaneInNoiseWith30PercentOutliers) {
  Rng rng(/*seed=*/4);
  constexpr int kPoints = 200;
  constexpr double kNoisePx = 0.5;
  for (int trial = 0; trial < 10; ++trial) {
    PlaneScene scene = MakePlaneScene(rng, kPoints, rng.Gaussian3(0.2), rng.Gaussian3(0.1));
    std::vector<char> outlier(kPoints, 0);
    for (int i = 0; i < kPoints; ++i) {
      if (i % 10 < 3) {  // 30 %: anywhere in the image
        outlier[i] = 1;
        scene.x2[i] = Eigen::Vector2d((rng.Uniform(0, 640) - 320) / kSceneFocalPx,
                                      (rng.Uniform(0, 480) - 240) / kSceneFocalPx);
      } else {
        scene.x1[i] += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) * kNoisePx / kSceneFocalPx;
        scene.x2[i] += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) * kNoisePx / kSceneFocalPx;
      }
    }
    // Noise on both sides: each transfer residual has ~0.7 px per axis, |e| ~ 1 px RMS.
    const HomographyEstimator estimator({.inlier_threshold = 2.5 / kSceneFocalPx, .seed = 7});
    const HomographyResult result = estimator.Estimate(scene.x1, scene.x2);
    ASSERT_TRUE(result.success) << result.message;
    int kept_inliers = 0, kept_outliers = 0;
    for (int i = 0; i < kPoints; ++i) {
      if (result.inlier_mask[i]) (outlier[i] ? kept_outliers : kept_inliers)++;
    }
    EXPECT_GE(kept_inliers, 0.97 * 140) << trial;
    EXPECT_LE(kept_outliers, 2) << trial;
    EXPECT_GT(result.num_iterations, 5);
    EXPECT_LT(result.num_iterations, 100) << "adaptive: ~25 samples at 70 % inliers";
    EXPECT_LT(TransferDifferencePx(result.H, scene.H()), 0.5) << trial;
    EXPECT_NEAR(result.rms_error * kSceneFocalPx, 2.0 * kNoisePx, 0.15);

    const TranslationEstimate t =
        SolvePlanarTranslation(scene.x1, scene.x2, scene.prior, result.inlier_mask);
    ASSERT_TRUE(t.success);
    EXPECT_LT((t.t_c2_c1 - scene.t).norm(), 0.01 * scene.t.norm() + 1e-3) << trial;
    // The reported covariance is in line with the actual error (3 sigma).
    const double sigma = std::sqrt(t.cov_t.trace());
    EXPECT_LT((t.t_c2_c1 - scene.t).norm(), 3.0 * sigma + 1e-12) << trial;
  }
}

TEST(HomographyEstimator, IsDeterministicForASeed) {
  Rng rng(/*seed=*/5);
  PlaneScene scene = MakePlaneScene(rng, 80, Eigen::Vector3d(0.1, 0.1, 0), Eigen::Vector3d::Zero());
  for (int i = 0; i < 30; ++i) scene.x2[i] += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) * 0.1;
  const HomographyEstimator estimator({.inlier_threshold = 0.004, .seed = 9});
  const HomographyResult a = estimator.Estimate(scene.x1, scene.x2);
  const HomographyResult b = estimator.Estimate(scene.x1, scene.x2);
  ASSERT_TRUE(a.success);
  EXPECT_EQ(a.H, b.H);
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
  EXPECT_EQ(a.num_iterations, b.num_iterations);
  const HomographyResult other =
      HomographyEstimator({.inlier_threshold = 0.004, .seed = 10}).Estimate(scene.x1, scene.x2);
  EXPECT_EQ(other.inlier_mask, a.inlier_mask) << "another seed finds the same consensus";
}

TEST(HomographyEstimator, RefinementLowersTheTransferError) {
  Rng rng(/*seed=*/6);
  PlaneScene scene =
      MakePlaneScene(rng, 60, Eigen::Vector3d(0.2, 0, 0.1), Eigen::Vector3d(0, 0.1, 0));
  for (auto& x : scene.x2) x += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) * 1e-3;
  Eigen::Matrix3d H = scene.H();
  H(0, 2) += 0.02;
  H(2, 0) -= 0.03;
  const double start = TransferDifferencePx(H, scene.H());
  const double rms = RefineHomography(scene.x1, scene.x2, 20, &H);
  EXPECT_GT(start, 5.0);
  EXPECT_LT(TransferDifferencePx(H, scene.H()), 0.3);
  EXPECT_NEAR(rms, 1e-3 * std::sqrt(2.0), 3e-4);  // norm of 2D noise of 1e-3 per axis
}

TEST(HomographyEstimator, ReportsWhatItCannotDo) {
  const HomographyEstimator estimator;
  const std::vector<Eigen::Vector2d> three = {{0, 0}, {1, 0}, {0, 1}};
  const HomographyResult few = estimator.Estimate(three, three);
  EXPECT_FALSE(few.success);
  EXPECT_THAT(few.message, HasSubstr("3 correspondences, need 4"));
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(0.01 * i, 0.02 * i);
  EXPECT_FALSE(estimator.Estimate(line, line).success);
  EXPECT_THAT([] { HomographyEstimator({.inlier_threshold = 0.0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("inlier_threshold = 0, must be > 0")));
  EXPECT_THAT([] { HomographyEstimator({.confidence = 1.0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("confidence")));
}

}  // namespace
}  // namespace mavis::vo
