#include "mavis/geometry/triangulation.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "optimization_scenes.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::Project;
using ::mavis::testing::RandomRotation;

constexpr double kFocalPx = 500.0;

// n cameras on a 1 m wide arc 5 m in front of the point, each looking at it with a small random
// roll and pointing error.
std::vector<SE3d> CamerasAround(Rng& rng, const Eigen::Vector3d& point, int n,
                                double baseline_m = 1.0) {
  std::vector<SE3d> poses;
  for (int i = 0; i < n; ++i) {
    const double s = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1) - 0.5;
    const Eigen::Vector3d center =
        point + Eigen::Vector3d(s * baseline_m, 0.1 * s * baseline_m, -5.0);
    // Camera z looks at the point, then a small random rotation.
    const Eigen::Vector3d z = (point - center).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
    Eigen::Matrix3d R_world_cam;
    R_world_cam << x, z.cross(x), z;
    const SO3d R = SO3d::FromMatrix(R_world_cam) * SO3d::Exp(0.05 * rng.Gaussian3());
    const SE3d T_world_cam(R, center);
    poses.push_back(T_world_cam.inverse());
  }
  return poses;
}

std::vector<Eigen::Vector2d> Observe(Rng& rng, const std::vector<SE3d>& poses,
                                     const Eigen::Vector3d& point, double noise_px) {
  std::vector<Eigen::Vector2d> x;
  for (const SE3d& T : poses) {
    x.push_back(Project(T, point) +
                Eigen::Vector2d(rng.Gaussian(0.0, noise_px), rng.Gaussian(0.0, noise_px)) /
                    kFocalPx);
  }
  return x;
}

TriangulationOptions DefaultOptions() {
  TriangulationOptions options;
  options.focal_px = kFocalPx;
  return options;
}

TEST(TriangulationAngleDeg, KnownAngles) {
  const Eigen::Vector3d p(0.0, 0.0, 0.0);
  EXPECT_NEAR(TriangulationAngleDeg({1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, p), 90.0, 1e-12);
  EXPECT_NEAR(TriangulationAngleDeg({1.0, 0.0, 0.0}, {2.0, 0.0, 0.0}, p), 0.0, 1e-12);
  EXPECT_NEAR(TriangulationAngleDeg({1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0}, p), 180.0, 1e-12);
  // 1 mm baseline at 10 m: atan(1e-4) rad, where acos(dot) would have lost half the digits.
  EXPECT_NEAR(TriangulationAngleDeg({0.0, 0.0, 10.0}, {0.001, 0.0, 10.0}, p),
              std::atan(1e-4) * 180.0 / std::numbers::pi, 1e-12);
}

TEST(TriangulatePoint, ExactOnNoiseFreeViews) {
  Rng rng(/*seed=*/21);
  for (int n : {2, 3, 5, 10}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Vector3d point = rng.Gaussian3(3.0);
      const auto poses = CamerasAround(rng, point, n);
      const auto x = Observe(rng, poses, point, 0.0);
      const TriangulatedPoint result = TriangulatePoint(poses, x, DefaultOptions());
      ASSERT_TRUE(result.ok()) << ToString(result.status);
      EXPECT_LT((result.point_world - point).norm(), 1e-9) << n << " views";
      EXPECT_LT(result.max_error_px, 1e-6);
      EXPECT_GT(result.max_angle_deg, 10.0);  // 1 m at 5 m: 11.4 deg
    }
  }
}

TEST(TriangulatePoint, GaussNewtonImprovesOnDltWithNoise) {
  Rng rng(/*seed=*/22);
  TriangulationOptions dlt_only = DefaultOptions();
  dlt_only.max_iterations = 0;
  double sum_error_dlt = 0.0;
  double sum_error_gn = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d point = rng.Gaussian3(3.0);
    const auto poses = CamerasAround(rng, point, 4);
    const auto x = Observe(rng, poses, point, 2.0);
    // The reprojection error GN minimises, summed over views.
    const auto reprojection = [&](const Eigen::Vector3d& p) {
      double sum = 0.0;
      for (std::size_t i = 0; i < poses.size(); ++i) sum += (Project(poses[i], p) - x[i]).norm();
      return sum;
    };
    sum_error_dlt += reprojection(TriangulatePoint(poses, x, dlt_only).point_world);
    sum_error_gn += reprojection(TriangulatePoint(poses, x, DefaultOptions()).point_world);
  }
  EXPECT_LT(sum_error_gn, sum_error_dlt);
}

// The covariance (J^T J)^-1 sigma^2 against the spread of Monte-Carlo estimates.
TEST(TriangulatePoint, CovarianceMatchesMonteCarloSpread) {
  Rng rng(/*seed=*/23);
  const Eigen::Vector3d point(0.5, -0.3, 2.0);
  const auto poses = CamerasAround(rng, point, 3);
  TriangulationOptions options = DefaultOptions();
  options.sigma_px = 1.5;
  const TriangulatedPoint exact = TriangulatePoint(poses, Observe(rng, poses, point, 0.0), options);
  ASSERT_TRUE(exact.ok());
  constexpr int kRuns = 4000;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> estimates;
  for (int run = 0; run < kRuns; ++run) {
    const TriangulatedPoint r = TriangulatePoint(poses, Observe(rng, poses, point, 1.5), options);
    ASSERT_NE(r.status, TriangulationStatus::kDegenerate);
    estimates.push_back(r.point_world);
    mean += r.point_world / kRuns;
  }
  for (const Eigen::Vector3d& e : estimates) {
    scatter += (e - mean) * (e - mean).transpose() / (kRuns - 1);
  }
  // Depth dominates (5 m range, 1 m baseline); compare the spread along each principal axis of
  // the predicted covariance and the total variance.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> predicted(exact.covariance);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d axis = predicted.eigenvectors().col(k);
    const double var_predicted = predicted.eigenvalues()(k);
    const double var_measured = axis.dot(scatter * axis);
    EXPECT_NEAR(var_measured / var_predicted, 1.0, 0.2) << "axis " << k;
  }
  EXPECT_NEAR(scatter.trace() / exact.covariance.trace(), 1.0, 0.2);
  EXPECT_LT((mean - point).norm(), 3.0 * std::sqrt(exact.covariance.trace() / kRuns) + 1e-3);
}

TEST(TriangulatePoint, ReportsTooFewViews) {
  Rng rng(/*seed=*/24);
  const Eigen::Vector3d point(0.0, 0.0, 0.0);
  const auto poses = CamerasAround(rng, point, 1);
  const TriangulatedPoint r = TriangulatePoint(poses, Observe(rng, poses, point, 0.0), {});
  EXPECT_EQ(r.status, TriangulationStatus::kTooFewViews);
  EXPECT_FALSE(r.ok());
}

TEST(TriangulatePoint, ReportsDegenerateForCoincidentViews) {
  Rng rng(/*seed=*/25);
  const Eigen::Vector3d point(1.0, 2.0, 3.0);
  auto poses = CamerasAround(rng, point, 1);
  poses.push_back(poses[0]);  // one ray twice: any point on it fits
  const TriangulatedPoint r =
      TriangulatePoint(poses, Observe(rng, poses, point, 0.0), DefaultOptions());
  EXPECT_EQ(r.status, TriangulationStatus::kDegenerate);
}

TEST(TriangulatePoint, ReportsSmallAngle) {
  Rng rng(/*seed=*/26);
  const Eigen::Vector3d point(0.0, 0.0, 0.0);
  const auto poses = CamerasAround(rng, point, 2, /*baseline_m=*/0.05);  // 0.57 deg at 5 m
  const TriangulatedPoint r =
      TriangulatePoint(poses, Observe(rng, poses, point, 0.0), DefaultOptions());
  EXPECT_EQ(r.status, TriangulationStatus::kSmallAngle);
  EXPECT_NEAR(r.max_angle_deg, 0.57, 0.02);
  TriangulationOptions lenient = DefaultOptions();
  lenient.min_angle_deg = 0.5;
  EXPECT_TRUE(TriangulatePoint(poses, Observe(rng, poses, point, 0.0), lenient).ok());
}

TEST(TriangulatePoint, ReportsBehindCamera) {
  Rng rng(/*seed=*/27);
  const Eigen::Vector3d point(0.0, 0.0, 0.0);
  auto poses = CamerasAround(rng, point, 2);
  auto x = Observe(rng, poses, point, 0.0);
  // The second camera turned round about its y axis: (x, y, z) -> (-x, y, -z), so the point
  // lies on the ray (u, -v, 1) at negative depth; the two rays still meet at the point.
  const SE3d turn(SO3d::RotY(std::numbers::pi), Eigen::Vector3d::Zero());
  poses[1] = turn * poses[1];
  x[1].y() = -x[1].y();
  const TriangulatedPoint r = TriangulatePoint(poses, x, DefaultOptions());
  EXPECT_EQ(r.status, TriangulationStatus::kBehindCamera);
}

TEST(TriangulatePoint, ReportsLargeError) {
  Rng rng(/*seed=*/28);
  const Eigen::Vector3d point(0.0, 0.0, 0.0);
  const auto poses = CamerasAround(rng, point, 3);
  auto x = Observe(rng, poses, point, 0.0);
  x[1].y() += 30.0 / kFocalPx;  // vertical: no point along the horizontal baseline explains it
  const TriangulatedPoint r = TriangulatePoint(poses, x, DefaultOptions());
  EXPECT_EQ(r.status, TriangulationStatus::kLargeError);
  EXPECT_GT(r.max_error_px, 4.0);
}

TEST(TriangulatePoint, StatusNamesAndBadInput) {
  EXPECT_EQ(ToString(TriangulationStatus::kOk), "ok");
  EXPECT_EQ(ToString(TriangulationStatus::kBehindCamera), "behind a camera");
  const std::vector<SE3d> poses(2);
  const std::vector<Eigen::Vector2d> one(1, Eigen::Vector2d::Zero());
  EXPECT_THROW(TriangulatePoint(poses, one, {}), std::logic_error);
  TriangulationOptions bad;
  bad.sigma_px = -1.0;
  EXPECT_THROW(bad.Check(), InvalidOptions);
}

}  // namespace
}  // namespace mavis
