#include "mavis/geometry/pose_optimizer.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "optimization_scenes.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::MatrixNear;
using ::mavis::testing::NumericJacobian;
using ::mavis::testing::PerturbPose;
using ::mavis::testing::PoseNear;
using ::mavis::testing::Project;
using ::mavis::testing::RandomPointInView;
using ::mavis::testing::RandomPose;
using ::testing::HasSubstr;

constexpr double kFocalPx = 500.0;
constexpr double kDegToRad = std::numbers::pi / 180.0;

// n points in front of T_cam_world, observed with Gaussian pixel noise of sigma_px per axis.
std::vector<PoseObservation> MakeObservations(Rng& rng, const SE3d& T_cam_world, int n,
                                              double noise_px, double sigma_px = 1.0) {
  std::vector<PoseObservation> observations(n);
  for (PoseObservation& obs : observations) {
    obs.point_world = RandomPointInView(rng, T_cam_world);
    const Eigen::Vector2d noise(rng.Gaussian(0.0, noise_px), rng.Gaussian(0.0, noise_px));
    obs.x_normalized = Project(T_cam_world, obs.point_world) + noise / kFocalPx;
    obs.sigma_px = sigma_px;
  }
  return observations;
}

PoseOptimizerOptions DefaultOptions() {
  PoseOptimizerOptions options;
  options.focal_px = kFocalPx;
  return options;
}

// Angle (rad) and translation (m) of the error between two poses.
std::pair<double, double> PoseError(const SE3d& a, const SE3d& b) {
  const SE3d d = a.inverse() * b;
  return {d.rotation().angle(), (a.inverse().translation() - b.inverse().translation()).norm()};
}

TEST(ProjectionJacobianRight, MatchesNumericDifferences) {
  Rng rng(/*seed=*/11);
  for (int i = 0; i < 20; ++i) {
    const SE3d T = RandomPose(rng);
    const Eigen::Vector3d p = RandomPointInView(rng, T);
    const auto f = [&](const Eigen::VectorXd& delta) -> Eigen::VectorXd {
      return Project(T * SE3d::Exp(delta), p);
    };
    const Eigen::MatrixXd J_numeric = NumericJacobian(f, Eigen::VectorXd::Zero(6));
    const Eigen::MatrixXd J = ProjectionJacobianRight(T, p);
    EXPECT_THAT(J, MatrixNear(J_numeric, 1e-8)) << "sample " << i;
  }
}

TEST(OptimizePose, ConvergesToTruthOnNoiseFreeData) {
  Rng rng(/*seed=*/1);
  for (int trial = 0; trial < 10; ++trial) {
    const SE3d T_truth = RandomPose(rng);
    const auto observations = MakeObservations(rng, T_truth, 100, /*noise_px=*/0.0);
    const SE3d T_initial = PerturbPose(rng, T_truth, 5.0 * kDegToRad, 0.2);
    const PoseOptimizerResult result = OptimizePose(T_initial, observations, DefaultOptions());
    ASSERT_TRUE(result.success) << result.message;
    EXPECT_THAT(result.T_cam_world, PoseNear(T_truth, 1e-9));
    EXPECT_EQ(result.num_inliers, 100);
    EXPECT_LT(result.rms_error_px, 1e-6);
    EXPECT_LE(result.num_iterations, 30);
  }
}

TEST(OptimizePose, OnePixelNoiseStaysWithinBounds) {
  Rng rng(/*seed=*/2);
  const SE3d T_truth = RandomPose(rng);
  const auto observations = MakeObservations(rng, T_truth, 200, /*noise_px=*/1.0);
  const SE3d T_initial = PerturbPose(rng, T_truth, 5.0 * kDegToRad, 0.2);
  const PoseOptimizerResult result = OptimizePose(T_initial, observations, DefaultOptions());
  ASSERT_TRUE(result.success) << result.message;
  const auto [angle_rad, position_m] = PoseError(result.T_cam_world, T_truth);
  // Points 2-8 m away over a 67 deg field of view, 200 of them: the 1-sigma errors are about
  // 0.02 deg and 5 mm; the bounds are ~5 sigma.
  EXPECT_LT(angle_rad, 0.1 * kDegToRad);
  EXPECT_LT(position_m, 0.03);
  // 2D error norm of unit Gaussian noise: rms sqrt(2) times sqrt((2n - 6) / 2n).
  EXPECT_NEAR(result.rms_error_px, std::sqrt(2.0), 0.15);
  EXPECT_EQ(result.num_inliers, 200);  // P(|e| > 5 sigma) = exp(-12.5) per point
}

TEST(OptimizePose, FlagsTwentyPercentOutliers) {
  Rng rng(/*seed=*/3);
  const SE3d T_truth = RandomPose(rng);
  auto observations = MakeObservations(rng, T_truth, 200, /*noise_px=*/1.0);
  std::vector<char> is_outlier(observations.size(), 0);
  for (std::size_t i = 0; i < observations.size(); i += 5) {
    const double angle = rng.Uniform(0.0, 2.0 * std::numbers::pi);
    const double offset_px = rng.Uniform(10.0, 80.0);
    observations[i].x_normalized +=
        offset_px / kFocalPx * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    is_outlier[i] = 1;
  }
  const SE3d T_initial = PerturbPose(rng, T_truth, 5.0 * kDegToRad, 0.2);
  const PoseOptimizerResult result = OptimizePose(T_initial, observations, DefaultOptions());
  ASSERT_TRUE(result.success) << result.message;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    EXPECT_EQ(result.inlier_mask[i], !is_outlier[i]) << "observation " << i;
  }
  EXPECT_EQ(result.num_inliers, 160);
  const auto [angle_rad, position_m] = PoseError(result.T_cam_world, T_truth);
  EXPECT_LT(angle_rad, 0.1 * kDegToRad);
  EXPECT_LT(position_m, 0.03);
  EXPECT_NEAR(result.rms_error_px, std::sqrt(2.0), 0.2);
}

// Mean normalised estimation error squared over Monte-Carlo runs: N runs of a 6-dof estimate
// give N * mean NEES ~ chi^2(6 N) when the covariance is right. Mixed sigmas check the weights.
double MeanNees(double huber_px, int runs, std::uint64_t seed) {
  Rng rng(seed);
  PoseOptimizerOptions options = DefaultOptions();
  options.huber_px = huber_px;
  double sum = 0.0;
  for (int run = 0; run < runs; ++run) {
    const SE3d T_truth = RandomPose(rng);
    auto observations = MakeObservations(rng, T_truth, 25, /*noise_px=*/1.0);
    const auto coarse = MakeObservations(rng, T_truth, 25, /*noise_px=*/2.0, /*sigma_px=*/2.0);
    observations.insert(observations.end(), coarse.begin(), coarse.end());
    const SE3d T_initial = PerturbPose(rng, T_truth, 2.0 * kDegToRad, 0.1);
    const PoseOptimizerResult result = OptimizePose(T_initial, observations, options);
    MAVIS_CHECK(result.success, "{}", result.message);
    const SE3d::Tangent e = (result.T_cam_world.inverse() * T_truth).Log();
    sum += e.dot(result.covariance.ldlt().solve(e));
  }
  return sum / runs;
}

TEST(OptimizePose, CovarianceIsConsistentWithMonteCarlo) {
  constexpr int kRuns = 300;
  const auto [lo, hi] = ::mavis::testing::ChiSquareBounds95(6.0 * kRuns);
  // Least squares (Huber threshold out of reach): the covariance is exact to first order.
  const double nees = MeanNees(/*huber_px=*/1e6, kRuns, /*seed=*/4);
  EXPECT_GT(nees, lo / kRuns);
  EXPECT_LT(nees, hi / kRuns);
  // The default Huber threshold (2 sigma) down-weights 13 % of Gaussian inliers, which costs a
  // few percent of efficiency: the NEES grows a little but stays near 6.
  const double nees_huber = MeanNees(/*huber_px=*/2.0, kRuns, /*seed=*/4);
  EXPECT_GT(nees_huber, lo / kRuns);
  EXPECT_LT(nees_huber, 1.15 * hi / kRuns);
}

TEST(OptimizePose, WithoutOutlierRoundsStillClassifies) {
  Rng rng(/*seed=*/5);
  const SE3d T_truth = RandomPose(rng);
  auto observations = MakeObservations(rng, T_truth, 50, /*noise_px=*/0.0);
  observations[7].x_normalized.x() += 50.0 / kFocalPx;
  PoseOptimizerOptions options = DefaultOptions();
  options.outlier_rounds = 0;
  const PoseOptimizerResult result = OptimizePose(T_truth, observations, options);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.inlier_mask[7], 0);
  EXPECT_EQ(result.num_inliers, 49);
  EXPECT_GT(result.errors_px[7], 40.0);
}

TEST(OptimizePose, PointBehindCameraIsAnOutlier) {
  Rng rng(/*seed=*/6);
  const SE3d T_truth = RandomPose(rng);
  auto observations = MakeObservations(rng, T_truth, 30, /*noise_px=*/0.0);
  // Mirror one point through the camera centre: same image ray, negative depth.
  const Eigen::Vector3d p_cam = T_truth * observations[0].point_world;
  observations[0].point_world = T_truth.inverse() * (-p_cam);
  const PoseOptimizerResult result = OptimizePose(T_truth, observations, DefaultOptions());
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.inlier_mask[0], 0);
  EXPECT_TRUE(std::isinf(result.errors_px[0]));
  EXPECT_THAT(result.T_cam_world, PoseNear(T_truth, 1e-9));
}

TEST(OptimizePose, ReportsTooFewObservations) {
  Rng rng(/*seed=*/7);
  const SE3d T_truth = RandomPose(rng);
  const auto observations = MakeObservations(rng, T_truth, 4, /*noise_px=*/0.0);
  const PoseOptimizerResult result = OptimizePose(T_truth, observations, DefaultOptions());
  EXPECT_FALSE(result.success);
  EXPECT_THAT(result.message, HasSubstr("need 6"));
  EXPECT_EQ(result.errors_px.size(), 4u);
}

TEST(OptimizePose, ReportsTooFewInliers) {
  Rng rng(/*seed=*/8);
  const SE3d T_truth = RandomPose(rng);
  auto observations = MakeObservations(rng, T_truth, 10, /*noise_px=*/0.0);
  // Scatter the observations: no pose explains them within 5 px.
  for (PoseObservation& obs : observations) {
    obs.x_normalized = Eigen::Vector2d(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.6, 0.6));
  }
  const PoseOptimizerResult result = OptimizePose(T_truth, observations, DefaultOptions());
  EXPECT_FALSE(result.success);
  EXPECT_THAT(result.message, HasSubstr("inliers"));
}

TEST(OptimizePose, RejectsBadOptionsAndInput) {
  Rng rng(/*seed=*/9);
  const SE3d T_truth = RandomPose(rng);
  auto observations = MakeObservations(rng, T_truth, 10, /*noise_px=*/0.0);
  PoseOptimizerOptions options = DefaultOptions();
  options.huber_px = 0.0;
  EXPECT_THROW(OptimizePose(T_truth, observations, options), InvalidOptions);
  observations[3].point_world.y() = std::nan("");
  EXPECT_THROW(OptimizePose(T_truth, observations, DefaultOptions()), std::logic_error);
  observations[3].point_world.y() = 1.0;
  observations[4].sigma_px = 0.0;
  EXPECT_THROW(OptimizePose(T_truth, observations, DefaultOptions()), std::logic_error);
}

}  // namespace
}  // namespace mavis
