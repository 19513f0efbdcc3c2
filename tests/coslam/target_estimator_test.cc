#include "mavis/coslam/target_estimator.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"

namespace mavis::coslam {
namespace {

TEST(TargetEstimator, MedoidIgnoresAnOutlier) {
  const std::vector<Eigen::Vector3d> points = {
      {0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.05, 0.05, 0}, {10, 10, 10}};
  EXPECT_EQ(MedoidIndex(points), 3);
  EXPECT_EQ(MedoidIndex({}), -1);
}

TEST(TargetEstimator, FollowsConstantVelocityAndGatesFarPoints) {
  TargetEstimatorOptions o;
  o.min_points = 5;
  TargetEstimator estimator(o);
  Rng rng(5);
  const Eigen::Vector3d v(0.5, -0.2, 0.0);
  TargetEstimate last;
  for (int k = 0; k < 90; ++k) {
    const double t = k / 30.0;
    const Eigen::Vector3d centre = Eigen::Vector3d(1, 2, 0.5) + v * t;
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 12; ++i) points.push_back(centre + rng.Gaussian3(0.05));
    points.push_back(centre + Eigen::Vector3d(3, 0, 0));  // far: must be rejected
    last = estimator.Update(1'000'000'000 + FromSeconds(t), points);
    ASSERT_TRUE(last.valid);
    if (k > 0) {
      ASSERT_EQ(last.rejected_indices.size(), 1u) << k;
      EXPECT_EQ(last.rejected_indices[0], 12);
    }
  }
  const Eigen::Vector3d truth = Eigen::Vector3d(1, 2, 0.5) + v * (89 / 30.0);
  EXPECT_LT((last.p_world - truth).norm(), 0.05);
  EXPECT_LT((last.v_world - v).norm(), 0.1);
}

TEST(TargetEstimator, RejectsTimeGoingBack) {
  TargetEstimator estimator;
  estimator.Update(100, {});
  EXPECT_THROW(estimator.Update(100, {}), InputError);
}

}  // namespace
}  // namespace mavis::coslam
