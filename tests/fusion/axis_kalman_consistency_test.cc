// Consistency of AxisKalmanFilter on simulated random-acceleration trajectories: the truth is
// integrated in fine sub-steps with white acceleration noise of the PSD the filter assumes, so
// the normalised estimation error squared (NEES) must follow chi-square(2).

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include "mavis/base/rng.h"
#include "mavis/fusion/axis_kalman_filter.h"

namespace mavis::fusion {
namespace {

struct NeesStats {
  double mean_nees = 0.0;
  double mean_nis = 0.0;
  double fraction_in_bounds = 0.0;  // of time steps whose run-average NEES is in the 95 % band
};

NeesStats RunMonteCarlo(double q_truth, double q_filter, std::uint64_t seed) {
  constexpr int kRuns = 40;
  constexpr int kSteps = 300;
  constexpr int kSubsteps = 10;
  constexpr double kDt = 0.01;
  constexpr double kVelocitySigma = 0.05;
  constexpr double kPositionSigma = 0.03;
  // chi-square(2 kRuns) / kRuns, 2.5 % and 97.5 % quantiles of chi-square(80) from a table.
  constexpr double kLow = 57.153 / kRuns;
  constexpr double kHigh = 106.629 / kRuns;
  Rng rng(seed);
  std::vector<double> nees_by_step(kSteps, 0.0);
  double nis_sum = 0.0;
  int nis_count = 0;
  for (int run = 0; run < kRuns; ++run) {
    AxisKalmanFilterOptions o;
    o.accel_noise_psd = q_filter;
    o.initial_position_sigma_m = 0.1;
    o.initial_velocity_sigma_mps = 0.2;
    AxisKalmanFilter filter(o);
    filter.Reset(0.0, 0.0);
    double p = rng.Gaussian(0.0, 0.1);
    double v = rng.Gaussian(0.0, 0.2);
    const double h = kDt / kSubsteps;
    for (int k = 0; k < kSteps; ++k) {
      const double u = 2.0 * std::sin(0.7 * k * kDt + run);  // known input (the IMU reading)
      for (int s = 0; s < kSubsteps; ++s) {
        const double a = u + rng.Gaussian(0.0, std::sqrt(q_truth / h));
        p += v * h + 0.5 * a * h * h;
        v += a * h;
      }
      filter.Predict(kDt, u);
      const AxisUpdateResult r = filter.UpdateVelocity(v + rng.Gaussian(0.0, kVelocitySigma),
                                                       kVelocitySigma * kVelocitySigma);
      nis_sum += r.nis;
      ++nis_count;
      if (k % 10 == 9) {
        filter.UpdatePosition(p + rng.Gaussian(0.0, kPositionSigma),
                              kPositionSigma * kPositionSigma);
      }
      const Eigen::Vector2d e(p - filter.position(), v - filter.velocity());
      const Eigen::Matrix2d P = filter.covariance().topLeftCorner<2, 2>();
      nees_by_step[k] += e.dot(P.ldlt().solve(e)) / kRuns;
    }
  }
  NeesStats stats;
  int in_bounds = 0;
  for (double n : nees_by_step) {
    stats.mean_nees += n / kSteps;
    in_bounds += n >= kLow && n <= kHigh;
  }
  stats.fraction_in_bounds = static_cast<double>(in_bounds) / kSteps;
  stats.mean_nis = nis_sum / nis_count;
  return stats;
}

TEST(AxisKalmanConsistency, NeesWithinChiSquareBounds) {
  const NeesStats s = RunMonteCarlo(/*q_truth=*/0.5, /*q_filter=*/0.5, /*seed=*/11);
  RecordProperty("mean_nees", std::to_string(s.mean_nees));
  RecordProperty("mean_nis", std::to_string(s.mean_nis));
  RecordProperty("fraction_in_bounds", std::to_string(s.fraction_in_bounds));
  EXPECT_NEAR(s.mean_nees, 2.0, 0.25);    // chi-square(2) has mean 2
  EXPECT_NEAR(s.mean_nis, 1.0, 0.1);      // chi-square(1) has mean 1
  EXPECT_GE(s.fraction_in_bounds, 0.88);  // 95 % expected
}

TEST(AxisKalmanConsistency, OverconfidentFilterFailsTheSameTest) {
  // A filter that believes in a tenth of the true process noise must be caught by the test.
  const NeesStats s = RunMonteCarlo(/*q_truth=*/0.5, /*q_filter=*/0.05, /*seed=*/11);
  RecordProperty("mean_nees", std::to_string(s.mean_nees));
  RecordProperty("fraction_in_bounds", std::to_string(s.fraction_in_bounds));
  EXPECT_GT(s.mean_nees, 3.0);
  EXPECT_LT(s.fraction_in_bounds, 0.5);
}

}  // namespace
}  // namespace mavis::fusion
