// Ransac: the generic loop on a 2D line fit with known answer, the adaptive iteration count,
// local optimisation, determinism and the options checks.

#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/geometry/ransac.h"

namespace mavis {
namespace {

using ::testing::HasSubstr;

// y = a x + b from two points; Refine is least squares on the inliers.
struct LineEstimator {
  using Model = Eigen::Vector2d;  // (a, b)
  static constexpr int kMinSamples = 2;
  std::vector<Eigen::Vector2d> points;
  mutable int num_refines = 0;

  int NumData() const { return static_cast<int>(points.size()); }
  void EstimateMinimal(std::span<const int> sample, std::vector<Model>* models) const {
    const Eigen::Vector2d p = points[sample[0]], q = points[sample[1]];
    if (std::abs(q.x() - p.x()) < 1e-12) return;
    const double a = (q.y() - p.y()) / (q.x() - p.x());
    models->emplace_back(a, p.y() - a * p.x());
  }
  double SquaredResidual(const Model& m, int i) const {
    const double r = points[i].y() - (m(0) * points[i].x() + m(1));
    return r * r;
  }
  bool Refine(std::span<const int> inliers, Model* m) const {
    ++num_refines;
    Eigen::MatrixXd A(inliers.size(), 2);
    Eigen::VectorXd y(inliers.size());
    for (size_t k = 0; k < inliers.size(); ++k) {
      A(k, 0) = points[inliers[k]].x();
      A(k, 1) = 1.0;
      y(k) = points[inliers[k]].y();
    }
    *m = A.colPivHouseholderQr().solve(y);
    return true;
  }
};

LineEstimator MakeLine(Rng& rng, int n, double outlier_ratio, double noise,
                       std::vector<char>* outlier) {
  LineEstimator e;
  outlier->assign(n, 0);
  for (int i = 0; i < n; ++i) {
    const double x = rng.Uniform(-10, 10);
    if (rng.Uniform() < outlier_ratio) {
      (*outlier)[i] = 1;
      e.points.emplace_back(x, rng.Uniform(-30, 30));
    } else {
      e.points.emplace_back(x, 2.0 * x - 1.0 + rng.Gaussian(0.0, noise));
    }
  }
  return e;
}

TEST(RansacIterationsNeeded, MatchesTheClosedForm) {
  // 1 - (1 - 0.5^2)^k >= 0.99  ->  k = ceil(log 0.01 / log 0.75) = 17.
  EXPECT_EQ(RansacIterationsNeeded(0.5, 2, 0.99), 17);
  // 70 % inliers, 4-point samples, 0.999: log(0.001) / log(1 - 0.2401) = 25.1 -> 26.
  EXPECT_EQ(RansacIterationsNeeded(0.7, 4, 0.999), 26);
  EXPECT_EQ(RansacIterationsNeeded(1.0, 5, 0.999), 0);
  EXPECT_EQ(RansacIterationsNeeded(0.0, 5, 0.999), std::numeric_limits<int>::max());
  EXPECT_GT(RansacIterationsNeeded(0.1, 5, 0.999), 60'000);
}

TEST(Ransac, FitsALineThrough40PercentOutliers) {
  Rng rng(/*seed=*/21);
  std::vector<char> outlier;
  const LineEstimator estimator = MakeLine(rng, 200, 0.4, 0.1, &outlier);
  const RansacResult<Eigen::Vector2d> result =
      Ransac(estimator, {.threshold = 0.3, .max_iterations = 500, .seed = 3});
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_NEAR(result.model(0), 2.0, 0.01);
  EXPECT_NEAR(result.model(1), -1.0, 0.05);
  int wrong = 0;
  for (size_t i = 0; i < outlier.size(); ++i) wrong += (result.inlier_mask[i] != 0) == outlier[i];
  EXPECT_LE(wrong, 6);  // inliers beyond 3 sigma plus outliers that happen to lie on the line
  EXPECT_GT(estimator.num_refines, 0);
  // Adaptive stop: 60 % inliers, 2 samples, 0.999 -> 16 samples suffice, far below the cap.
  EXPECT_LT(result.num_iterations, 60);
  EXPECT_NEAR(result.inlier_ratio(), static_cast<double>(result.num_inliers) / 200, 1e-15);
}

TEST(Ransac, LocalOptimisationIsOptional) {
  Rng rng(/*seed=*/22);
  std::vector<char> outlier;
  const LineEstimator estimator = MakeLine(rng, 100, 0.3, 0.1, &outlier);
  const RansacResult<Eigen::Vector2d> result =
      Ransac(estimator, {.threshold = 0.3, .local_optimization = false});
  ASSERT_TRUE(result.success);
  // Only the final polish refines: at most a few rounds.
  EXPECT_LE(estimator.num_refines, 4);
  EXPECT_NEAR(result.model(0), 2.0, 0.02);
}

TEST(Ransac, IsDeterministicForASeed) {
  Rng rng(/*seed=*/23);
  std::vector<char> outlier;
  const LineEstimator estimator = MakeLine(rng, 100, 0.5, 0.1, &outlier);
  const RansacOptions options{.threshold = 0.3, .seed = 42};
  const auto a = Ransac(estimator, options);
  const auto b = Ransac(estimator, options);
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
  EXPECT_EQ(a.num_iterations, b.num_iterations);
}

TEST(Ransac, ReportsTooFewDataAndNoConsensus) {
  LineEstimator one;
  one.points = {{0.0, 0.0}};
  const auto few = Ransac(one, {});
  EXPECT_FALSE(few.success);
  EXPECT_THAT(few.message, HasSubstr("1 data, need at least 2"));
  EXPECT_EQ(few.inlier_mask.size(), 1u);
  LineEstimator vertical;  // every sample degenerate: no model at all
  for (int i = 0; i < 10; ++i) vertical.points.emplace_back(1.0, i);
  const auto none = Ransac(vertical, {.max_iterations = 20});
  EXPECT_FALSE(none.success);
  EXPECT_THAT(none.message, HasSubstr("no consensus"));
  EXPECT_EQ(none.num_iterations, 20);
}

TEST(RansacOptions, CheckNamesTheField) {
  EXPECT_THAT([] { RansacOptions{.threshold = 0.0}.Check(); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("threshold = 0, must be > 0")));
  EXPECT_THAT([] { RansacOptions{.confidence = 1.0}.Check(); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("confidence")));
  const RansacOptions inverted{.min_iterations = 50, .max_iterations = 10};
  EXPECT_THAT([&] { inverted.Check(); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("max_iterations")));
}

}  // namespace
}  // namespace mavis
