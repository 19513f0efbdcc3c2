// Mahalanobis reprojection gates and the sequential EKF point refinement on synthetic views.

#include "mavis/coslam/reprojection_check.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/base/rng.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/geometry/so3.h"

namespace mavis::coslam {
namespace {

class ReprojectionCheckTest : public ::testing::Test {
 protected:
  ReprojectionCheckTest() : camera_(Eigen::Vector4d(500.0, 500.0, 319.5, 239.5), 640, 480) {}

  // A camera on a 4 m arc around the origin, looking at it.
  SE3d PoseOnArc(double angle_rad) const {
    const Eigen::Vector3d c(4.0 * std::sin(angle_rad), 0.0, -4.0 * std::cos(angle_rad));
    return SE3d(SO3d::RotY(-angle_rad), c);
  }

  PointView View(const SE3d& T_world_cam, const Eigen::Vector3d& p_world, double noise_px,
                 Rng* rng) const {
    PointView v;
    v.camera = &camera_;
    v.T_world_cam = T_world_cam;
    EXPECT_TRUE(camera_.Project(T_world_cam.inverse() * p_world, &v.uv));
    if (rng != nullptr) v.uv += noise_px * Eigen::Vector2d(rng->Gaussian(), rng->Gaussian());
    return v;
  }

  PinholeCamera camera_;
};

TEST_F(ReprojectionCheckTest, DistanceIsThePixelOffsetOverTheCombinedSigma) {
  PointEstimate point;
  point.p_world = {0.1, -0.2, 0.3};
  point.covariance = 1e-12 * Eigen::Matrix3d::Identity();
  PointView view = View(PoseOnArc(0.2), point.p_world, 0.0, nullptr);
  EXPECT_NEAR(*MahalanobisReprojection(point, view, 10.0), 0.0, 1e-6);
  view.uv.x() += 3.0;
  EXPECT_NEAR(*MahalanobisReprojection(point, view, 10.0), 3.0 / std::sqrt(10.0), 1e-6);
  // An uncertain point widens the gate.
  point.covariance = 0.05 * Eigen::Matrix3d::Identity();
  EXPECT_LT(*MahalanobisReprojection(point, view, 10.0), 3.0 / std::sqrt(10.0) - 0.1);
}

TEST_F(ReprojectionCheckTest, PointBehindTheCameraDoesNotProject) {
  PointEstimate point;
  point.p_world = {0.0, 0.0, -10.0};  // behind the camera at angle 0 (at z = -4 looking +z)
  const PointView view{&camera_, PoseOnArc(0.0), {320.0, 240.0}};
  EXPECT_FALSE(MahalanobisReprojection(point, view, 10.0).has_value());
  EXPECT_FALSE(IsStaticConsistent(point, std::vector<PointView>{view}));
}

TEST_F(ReprojectionCheckTest, StaticTestAcceptsAStillPointAndRejectsAMovedOne) {
  Rng rng(7);
  PointEstimate point;
  point.p_world = {0.2, 0.1, 0.0};
  point.covariance = 1e-4 * Eigen::Matrix3d::Identity();  // 1 cm
  std::vector<PointView> still, moved;
  for (int k = 0; k < 6; ++k) {
    const SE3d T = PoseOnArc(-0.3 + 0.12 * k);
    still.push_back(View(T, point.p_world, 1.0, &rng));
    // The point moved 0.1 m between the views.
    moved.push_back(View(T, point.p_world + Eigen::Vector3d(0.0, 0.02 * k, 0.0), 1.0, &rng));
  }
  EXPECT_TRUE(IsStaticConsistent(point, still, 12.0, 1.0 + 1.5));  // 1 px noise, ~2.5 sigma
  EXPECT_FALSE(IsStaticConsistent(point, moved, 12.0, 2.5));
  EXPECT_FALSE(IsStaticConsistent(point, {}, 12.0, 2.5));
}

TEST_F(ReprojectionCheckTest, SequentialRefinementConvergesAndStaysConsistent) {
  const Eigen::Vector3d truth(0.1, -0.1, 0.2);
  const double sigma_px = 1.0;
  int outside_3_sigma = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Rng rng(seed);
    PointEstimate point;
    point.p_world = truth + Eigen::Vector3d(0.15, -0.1, 0.12);
    point.covariance = 0.04 * Eigen::Matrix3d::Identity();  // 0.2 m prior
    double previous_trace = point.covariance.trace();
    for (int k = 0; k < 40; ++k) {
      const PointView v = View(PoseOnArc(-0.4 + 0.02 * k), truth, sigma_px, &rng);
      ASSERT_TRUE(RefinePointSequential(v, sigma_px * sigma_px, 1e3, &point)) << k;
      EXPECT_LE(point.covariance.trace(), previous_trace + 1e-15);
      previous_trace = point.covariance.trace();
    }
    const Eigen::Vector3d e = point.p_world - truth;
    EXPECT_LT(e.norm(), 0.03) << seed;
    // The covariance describes the error: chi2(3) at 99.7 % is 14.2.
    if (e.dot(point.covariance.inverse() * e) > 14.2) ++outside_3_sigma;
  }
  EXPECT_LE(outside_3_sigma, 1);
}

TEST_F(ReprojectionCheckTest, GatedOutlierLeavesThePointUntouched) {
  PointEstimate point;
  point.p_world = {0.0, 0.0, 0.0};
  point.covariance = 1e-4 * Eigen::Matrix3d::Identity();
  PointView v = View(PoseOnArc(0.1), point.p_world, 0.0, nullptr);
  v.uv.y() += 50.0;
  const PointEstimate before = point;
  EXPECT_FALSE(RefinePointSequential(v, 10.0, 2.0, &point));
  EXPECT_EQ(point.p_world, before.p_world);
  EXPECT_EQ(point.covariance, before.covariance);
}

}  // namespace
}  // namespace mavis::coslam
