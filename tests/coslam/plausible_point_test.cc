// The map's guard against degenerate triangulations (internal/system_state.h): rays from one
// camera centre that diverge pass the triangulation's ray-angle test and meet at that centre.

#include <vector>

#include <gtest/gtest.h>

#include "mavis/coslam/internal/system_state.h"
#include "mavis/geometry/triangulation.h"

namespace mavis::coslam::internal {
namespace {

SE3d CameraAt(const Eigen::Vector3d& centre) {
  return SE3d(SO3d(), centre).inverse();  // T_cam_world of a camera looking along +z
}

TEST(PlausiblePoint, RejectsTheCentreOfACameraThatDidNotMove) {
  const CoSlamOptions o;
  // Two views 2 mm apart (a standing camera's pose noise) of two different directions.
  const std::vector<SE3d> T_cam_world = {CameraAt({0, 0, 0}), CameraAt({0.002, 0, 0})};
  const std::vector<Eigen::Vector2d> xn = {{0.1, 0.0}, {-0.1, 0.0}};
  TriangulationOptions to;
  to.min_angle_deg = 1.0;
  to.max_error_px = 3.0;
  const TriangulatedPoint t = TriangulatePoint(T_cam_world, xn, to);
  // The triangulation alone lets it through (~11 deg between the observed rays), at the centre.
  ASSERT_TRUE(t.ok()) << ToString(t.status);
  EXPECT_LT(t.point_world.norm(), 0.05);
  EXPECT_FALSE(PlausiblePoint(o, t.point_world, T_cam_world, 1.0));
}

TEST(PlausiblePoint, AcceptsAWellTriangulatedPointAndChecksDistanceAndAngle) {
  const CoSlamOptions o;
  const std::vector<SE3d> T_cam_world = {CameraAt({0, 0, 0}), CameraAt({0.5, 0, 0})};
  EXPECT_TRUE(PlausiblePoint(o, {0.25, 0.0, 3.0}, T_cam_world, 1.0));  // 9.5 deg at the point
  EXPECT_FALSE(PlausiblePoint(o, {0.25, 0.0, 3.0}, T_cam_world, 12.0));
  EXPECT_FALSE(PlausiblePoint(o, {0.25, 0.0, 100.0}, T_cam_world, 0.0));  // beyond 40 m
  EXPECT_FALSE(PlausiblePoint(o, {0.1, 0.0, 0.1}, T_cam_world, 0.0));     // at a camera
  EXPECT_FALSE(PlausiblePoint(o, Eigen::Vector3d::Constant(NAN), T_cam_world, 0.0));
}

}  // namespace
}  // namespace mavis::coslam::internal
