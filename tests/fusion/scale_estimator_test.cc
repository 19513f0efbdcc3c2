#include "mavis/fusion/scale_estimator.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"

namespace mavis::fusion {
namespace {

// Pairs of displacements between keyframes: true metric d_i (0.2..1 m), SLAM sees d_i / lambda
// with noise sigma_x, the metric source d_i with noise sigma_y.
void AddPairs(ScaleEstimator& est, double lambda, int n, Rng& rng) {
  const ScaleEstimatorOptions& o = est.options();
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d = rng.Gaussian3(1.0);
    d *= rng.Uniform(0.2, 1.0) / d.norm();
    const Eigen::Vector3d x = d / lambda + rng.Gaussian3(o.sigma_slam);
    const Eigen::Vector3d y = d + rng.Gaussian3(o.sigma_metric);
    est.AddPair(x, y);
  }
}

TEST(ScaleEstimator, ClosedFormMinimisesTheLikelihood) {
  Rng rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const double sxx = rng.Uniform(0.5, 5.0), syy = rng.Uniform(0.5, 5.0);
    const double sxy = rng.Uniform(0.1, 0.9) * std::sqrt(sxx * syy);
    const double sx = rng.Uniform(0.01, 0.3), sy = rng.Uniform(0.01, 0.3);
    const double l = ScaleEstimator::MlScale(sxx, syy, sxy, sx, sy);
    const double f = ScaleEstimator::NegLogLikelihood(l, sxx, syy, sxy, sx, sy);
    for (const double d : {-1e-3, 1e-3, -0.1, 0.1}) {
      EXPECT_LE(f, ScaleEstimator::NegLogLikelihood(l * (1.0 + d), sxx, syy, sxy, sx, sy));
    }
  }
  // No SLAM noise: least squares of y on x. No metric noise: of x on y.
  EXPECT_NEAR(ScaleEstimator::MlScale(2.0, 9.0, 4.0, 1e-9, 1.0), 4.0 / 2.0, 1e-6);
  EXPECT_NEAR(ScaleEstimator::MlScale(2.0, 9.0, 4.0, 1.0, 1e-9), 9.0 / 4.0, 1e-6);
}

TEST(ScaleEstimator, RecoversAKnownScaleWithAnHonestSigma) {
  // Over seeded runs the error divided by the reported sigma has unit spread.
  const ScaleEstimatorOptions o{.sigma_slam = 0.01, .sigma_metric = 0.02};
  double sum_sq = 0.0;
  constexpr int kRuns = 200;
  for (int run = 0; run < kRuns; ++run) {
    Rng rng(100 + run);
    ScaleEstimator est(o);
    AddPairs(est, 0.37, 30, rng);
    ASSERT_TRUE(est.ready());
    const double z = (est.scale() - 0.37) / est.scale_sigma();
    sum_sq += z * z;
    EXPECT_NEAR(est.scale(), 0.37, 0.02 * 0.37);
  }
  const double rms_z = std::sqrt(sum_sq / kRuns);
  EXPECT_GT(rms_z, 0.8);
  EXPECT_LT(rms_z, 1.2);
}

TEST(ScaleEstimator, MinimumPairsShortPairsAndOutliers) {
  ScaleEstimator est({.sigma_slam = 0.01, .sigma_metric = 0.01, .initial_scale = 1.5});
  EXPECT_EQ(est.AddPair({0.01, 0, 0}, {0.02, 0, 0}).status, ScalePairStatus::kTooShort);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(est.AddPair({0.5, 0.1 * i, 0}, {1.0, 0.2 * i, 0}).status, ScalePairStatus::kAccepted);
    EXPECT_DOUBLE_EQ(est.scale(), 1.5);  // fewer than 5 pairs: the initial scale
    EXPECT_TRUE(std::isinf(est.scale_sigma()));
  }
  EXPECT_EQ(est.AddPair({0.3, 0, 0.1}, {0.6, 0, 0.2}).status, ScalePairStatus::kAccepted);
  ASSERT_TRUE(est.ready());
  EXPECT_NEAR(est.scale(), 2.0, 1e-9);
  // 6x and 0.1x the median: outliers; 4x is inside [0.2, 5] x median.
  EXPECT_EQ(est.AddPair({0.1, 0, 0}, {1.2, 0, 0}).status, ScalePairStatus::kOutlier);
  EXPECT_EQ(est.AddPair({1.0, 0, 0}, {0.2, 0, 0}).status, ScalePairStatus::kOutlier);
  EXPECT_EQ(est.AddPair({0.1, 0, 0}, {-0.2, 0, 0}).status, ScalePairStatus::kOutlier);
  EXPECT_EQ(est.AddPair({0.1, 0, 0}, {0.8, 0, 0}).status, ScalePairStatus::kAccepted);
  EXPECT_EQ(est.num_rejected(), 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(est.AddPair({nan, 0, 0}, {1, 0, 0}).status, ScalePairStatus::kInvalid);
  EXPECT_THROW(ScaleEstimator({.sigma_slam = 0.0}), InvalidOptions);
}

}  // namespace
}  // namespace mavis::fusion
