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
    // Reported from the confirming measurement on; gated from the step after it.
    ASSERT_EQ(last.valid, k + 1 >= o.confirm_measurements) << k;
    if (k >= o.confirm_measurements) {
      ASSERT_EQ(last.rejected_indices.size(), 1u) << k;
      EXPECT_EQ(last.rejected_indices[0], 12);
    }
  }
  const Eigen::Vector3d truth = Eigen::Vector3d(1, 2, 0.5) + v * (89 / 30.0);
  EXPECT_LT((last.p_world - truth).norm(), 0.05);
  EXPECT_LT((last.v_world - v).norm(), 0.1);
}

// Points on the near half of a vertical cylinder, as two cameras 40 deg apart see it: the medoid
// lies on the surface, the cylinder fit at the axis.
std::vector<Eigen::Vector3d> VisibleSurface(const Eigen::Vector3d& axis, double radius,
                                            const std::vector<Eigen::Vector3d>& cameras,
                                            int per_camera, Rng* rng,
                                            std::vector<Eigen::Vector3d>* viewpoints) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& c : cameras) {
    const Eigen::Vector2d to_camera = (c - axis).head<2>().normalized();
    const double a0 = std::atan2(to_camera.y(), to_camera.x());
    for (int i = 0; i < per_camera; ++i) {
      const double a = a0 + rng->Uniform(-1.2, 1.2);  // +-69 deg of the arc facing the camera
      Eigen::Vector3d p = axis + Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a),
                                                 rng->Uniform(-0.5, 0.5));
      p += rng->Gaussian3(0.02);
      points.push_back(p);
      viewpoints->push_back(c);
    }
  }
  return points;
}

TEST(TargetEstimator, CylinderFitRemovesTheSurfaceBias) {
  Rng rng(11);
  const Eigen::Vector3d axis(0.4, -0.2, 0.6);
  const std::vector<Eigen::Vector3d> cameras = {{0.4, -2.5, 1.0}, {1.9, -2.0, 1.0}};
  TargetEstimatorOptions plain;
  plain.min_points = 5;
  TargetEstimatorOptions fitted = plain;
  fitted.radius_m = 0.3;
  fitted.innovation_gate = 13.8;  // chi-square 2 dof, 99.9 %
  TargetEstimator a(plain), b(fitted);
  double sum_plain = 0.0, sum_fitted = 0.0;
  const int n = 50;
  for (int k = 0; k < n; ++k) {
    std::vector<Eigen::Vector3d> viewpoints;
    const std::vector<Eigen::Vector3d> points =
        VisibleSurface(axis, 0.3, cameras, 15, &rng, &viewpoints);
    const Timestamp t = 1'000'000'000 + k * 100'000'000LL;
    const TargetEstimate ea = a.Update(t, points);
    const TargetEstimate eb = b.Update(t, points, viewpoints);
    ASSERT_EQ(eb.measured, k + 1 >= fitted.confirm_measurements) << k;
    sum_plain += (ea.p_medoid_world - axis).head<2>().squaredNorm();
    sum_fitted += (eb.p_measured_world - axis).head<2>().squaredNorm();
  }
  const double rms_plain = std::sqrt(sum_plain / n), rms_fitted = std::sqrt(sum_fitted / n);
  // The medoid is about a radius off; the fit a few centimetres (0.02 m point noise).
  EXPECT_GT(rms_plain, 0.2);
  EXPECT_LT(rms_fitted, 0.05);
  EXPECT_LT((b.last().p_world - axis).head<2>().norm(), 0.05);
}

// n points around c, 0.02 m noise.
std::vector<Eigen::Vector3d> Cloud(const Eigen::Vector3d& c, int n, Rng* rng) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) points.push_back(c + rng->Gaussian3(0.02));
  return points;
}

TEST(TargetEstimator, InnovationGateHoldsAJumpThenRestarts) {
  TargetEstimatorOptions o;
  o.min_points = 5;
  o.innovation_gate = 13.8;
  o.max_gate_rejections = 5;
  TargetEstimator estimator(o);
  Rng rng(3);
  const auto cloud = [&](const Eigen::Vector3d& c) { return Cloud(c, 12, &rng); };
  Timestamp t = 1'000'000'000;
  for (int k = 0; k < 20; ++k, t += 100'000'000) estimator.Update(t, cloud({0, 0, 0.5}));
  // A sudden 1 m jump (inside the point gate): held for max_gate_rejections - 1 steps...
  for (int k = 0; k < 4; ++k, t += 100'000'000) {
    const TargetEstimate e = estimator.Update(t, cloud({1.0, 0, 0.5}));
    EXPECT_TRUE(e.gated) << k;
    EXPECT_FALSE(e.measured) << k;
    EXPECT_LT(e.p_world.head<2>().norm(), 0.1) << k;
  }
  // ... then the filter restarts on it.
  const TargetEstimate e = estimator.Update(t, cloud({1.0, 0, 0.5}));
  EXPECT_TRUE(e.measured);
  EXPECT_LT((e.p_world - Eigen::Vector3d(1.0, 0, 0.5)).head<2>().norm(), 0.05);
}

// Wrong inter-camera matches can be certain dynamic points for a step or two: a cluster of
// them must not start an estimate. A cluster that stays does, after confirm_measurements steps.
TEST(TargetEstimator, AShortLivedClusterStartsNoEstimate) {
  TargetEstimatorOptions o;
  o.min_points = 3;
  o.confirm_measurements = 3;
  TargetEstimator estimator(o);
  Rng rng(7);
  const auto cloud = [&](const Eigen::Vector3d& c) { return Cloud(c, 4, &rng); };
  Timestamp t = 1'000'000'000;
  // Two steps of a ghost, a step without points, two steps of another ghost 3 m away.
  EXPECT_FALSE(estimator.Update(t += 50'000'000, cloud({2, 0, 1})).valid);
  EXPECT_FALSE(estimator.Update(t += 50'000'000, cloud({2, 0, 1})).valid);
  EXPECT_FALSE(estimator.Update(t += 50'000'000, {}).valid);
  EXPECT_FALSE(estimator.Update(t += 50'000'000, cloud({-1, 0, 1})).valid);
  // A jump beyond gate_m breaks the sequence too.
  EXPECT_FALSE(estimator.Update(t += 50'000'000, cloud({-1, 0, 1})).valid);
  EXPECT_FALSE(estimator.Update(t += 50'000'000, cloud({1.5, 2, 1})).valid);
  // Three steps in a row, together: reported on the third.
  const TargetEstimate e = estimator.Update(t += 50'000'000, cloud({1.5, 2, 1}));
  EXPECT_FALSE(e.valid);
  const TargetEstimate f = estimator.Update(t += 50'000'000, cloud({1.5, 2, 1}));
  EXPECT_TRUE(f.valid);
  EXPECT_TRUE(f.measured);
  EXPECT_LT((f.p_world - Eigen::Vector3d(1.5, 2, 1)).norm(), 0.05);
}

TEST(TargetEstimator, RejectsTimeGoingBack) {
  TargetEstimator estimator;
  estimator.Update(100, {});
  EXPECT_THROW(estimator.Update(100, {}), InputError);
}

}  // namespace
}  // namespace mavis::coslam
