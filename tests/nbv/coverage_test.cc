#include "mavis/nbv/coverage.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/nbv/coverage_confidence.h"
#include "mavis/nbv/mesh_ray_caster.h"
#include "nbv_test_meshes.h"

namespace mavis::nbv {
namespace {

using testing::FloorGrid;
using ::testing::HasSubstr;
using testing::TestCamera;
using ::testing::ThrowsMessage;

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

int NearestFace(const CoverageResult& coverage, const Eigen::Vector3d& p) {
  int best = -1;
  double best_d = 1e300;
  for (std::size_t f = 0; f < coverage.geometry.size(); ++f) {
    const double d = (coverage.geometry.centroids[f] - p).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(f);
    }
  }
  return best;
}

TEST(MeshRayCaster, HitsTheNearestTriangle) {
  TriangleMesh mesh = FloorGrid(2, 2.0, 0.0);
  testing::AppendGrid(2, 1.0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitX(),
                      Eigen::Vector3d::UnitY(), &mesh);
  const MeshRayCaster caster(mesh);
  const auto hit = caster.Cast(Eigen::Vector3d(0.1, 0.1, 5), Eigen::Vector3d(0, 0, -2), 100.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance_m, 4.0, 1e-5);
  EXPECT_GE(hit->triangle_index, 8);  // the upper grid's faces come after the floor's 8
  EXPECT_FALSE(caster.Cast(Eigen::Vector3d(5, 5, 5), Eigen::Vector3d(0, 0, -1), 100.0));
  EXPECT_FALSE(caster.Visible(Eigen::Vector3d(0.1, 0.1, 5), Eigen::Vector3d(0.1, 0.1, 0)));
  EXPECT_TRUE(caster.Visible(Eigen::Vector3d(0.9, 0.9, 5), Eigen::Vector3d(0.9, 0.9, 0)));
}

// A floor with a small roof 1 m above its centre: a camera straight above sees the roof and the
// floor around it, not the floor under it; a camera far to the side sees under the roof.
TEST(Coverage, FaceBehindAnOccluderIsNotSeen) {
  TriangleMesh mesh = FloorGrid(10, 4.0, 0.0);
  const int num_floor_faces = static_cast<int>(mesh.triangles.size());
  testing::AppendGrid(2, 1.0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitX(),
                      Eigen::Vector3d::UnitY(), &mesh);
  const CameraView above = TestCamera(LookAt(Eigen::Vector3d(0, 0, 4), Eigen::Vector3d(0, 0, 0)));
  CoverageOptions options;
  options.hole_border_rings = 0;
  const CoverageResult top = EvaluateCoverage(mesh, {above}, options);
  // Floor face under the roof centre: hidden; floor face near the edge: seen; roof: seen.
  const int under = NearestFace(top, Eigen::Vector3d(0.1, 0.1, 0));
  const int open = NearestFace(top, Eigen::Vector3d(1.5, 1.5, 0));
  ASSERT_LT(under, num_floor_faces);
  ASSERT_LT(open, num_floor_faces);
  EXPECT_EQ(top.faces[under].num_views, 0);
  EXPECT_EQ(top.faces[open].num_views, 1);
  for (int f = num_floor_faces; f < static_cast<int>(mesh.triangles.size()); ++f) {
    EXPECT_EQ(top.faces[f].num_views, 1) << "roof face " << f;
  }
  // From above and to the side, the floor just inside the roof's edge shows under it (the ray
  // passes the roof plane at x = 0.8), the floor deeper under the roof does not (x = 0.4).
  const CameraView side =
      TestCamera(LookAt(Eigen::Vector3d(1.8, 0.1, 3.0), Eigen::Vector3d(0, 0.1, 0)));
  const CoverageResult oblique = EvaluateCoverage(mesh, {side}, options);
  const int rim = NearestFace(oblique, Eigen::Vector3d(0.3, 0.1, 0));
  EXPECT_EQ(oblique.faces[rim].num_views, 1);
  EXPECT_NEAR(oblique.faces[rim].best_view_angle_deg, std::atan(0.5) * kDegPerRad, 3.0);
  EXPECT_EQ(oblique.faces[NearestFace(oblique, Eigen::Vector3d(-0.3, 0.1, 0))].num_views, 0);
}

TEST(Coverage, BackFacesAndFacesOutsideTheImageAreNotSeen) {
  const TriangleMesh mesh = FloorGrid(4, 2.0, 0.0);
  const CameraView below = TestCamera(LookAt(Eigen::Vector3d(0, 0, -3), Eigen::Vector3d(0, 0, 0)));
  const CameraView away = TestCamera(LookAt(Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(0, 0, 6)));
  const CoverageResult coverage = EvaluateCoverage(mesh, {below, away}, {});
  for (const FaceCoverage& face : coverage.faces) EXPECT_EQ(face.num_views, 0);
  EXPECT_DOUBLE_EQ(coverage.summary.unseen_fraction(), 1.0);
}

TEST(Coverage, TriangulationAngleOfTwoCamerasIsTheAnalyticAngle) {
  const Eigen::Vector3d point(0, 0, 0);
  for (const double baseline : {0.2, 1.0, 3.0}) {
    const double height = 4.0;
    const std::vector<Eigen::Vector3d> centers = {Eigen::Vector3d(-baseline / 2, 0, height),
                                                  Eigen::Vector3d(baseline / 2, 0, height),
                                                  Eigen::Vector3d(0, 0, height)};
    const double expected = 2.0 * std::atan(baseline / 2 / height) * kDegPerRad;
    EXPECT_NEAR(MaxTriangulationAngleDeg(point, centers), expected, 1e-9);
  }
  // Through the coverage: the angle at a face centroid seen by two cameras.
  const TriangleMesh mesh = FloorGrid(1, 0.2, 0.0);
  const Eigen::Vector3d a(-1.0, 0.3, 3.0);
  const Eigen::Vector3d b(1.5, -0.2, 3.5);
  const CoverageResult coverage = EvaluateCoverage(mesh,
                                                   {TestCamera(LookAt(a, Eigen::Vector3d::Zero())),
                                                    TestCamera(LookAt(b, Eigen::Vector3d::Zero()))},
                                                   CoverageOptions{.hole_border_rings = 0});
  for (std::size_t f = 0; f < coverage.faces.size(); ++f) {
    const Eigen::Vector3d c = coverage.geometry.centroids[f];
    const double expected = std::acos((a - c).normalized().dot((b - c).normalized())) * kDegPerRad;
    EXPECT_EQ(coverage.faces[f].num_views, 2);
    EXPECT_NEAR(coverage.faces[f].max_triangulation_angle_deg, expected, 1e-6);
  }
}

TEST(Coverage, ClassifiesReconstructedWeakAndUnseenFaces) {
  // Left half of a floor seen by three wide-baseline cameras, right half by three cameras a
  // few centimetres apart; a wall facing away from all of them is unseen.
  TriangleMesh mesh = FloorGrid(20, 8.0, 0.0);
  testing::AppendGrid(4, 1.0, Eigen::Vector3d(0, 5, 0.5), Eigen::Vector3d::UnitZ(),
                      Eigen::Vector3d::UnitX(), &mesh);  // normal +y, away from the cameras
  std::vector<CameraView> views;
  for (const double dx : {-2.0, 0.0, 2.0}) {
    views.push_back(TestCamera(LookAt(Eigen::Vector3d(-2 + dx, 0, 5), Eigen::Vector3d(-2, 0, 0))));
  }
  for (const double dx : {-0.02, 0.0, 0.02}) {
    views.push_back(TestCamera(LookAt(Eigen::Vector3d(2 + dx, 0, 5), Eigen::Vector3d(2, 0, 0))));
  }
  CoverageOptions options;
  options.max_view_angle_deg = 50.0;
  options.hole_border_rings = 1;
  const CoverageResult coverage = EvaluateCoverage(mesh, views, options);
  const auto state_at = [&](const Eigen::Vector3d& p) {
    return coverage.faces[NearestFace(coverage, p)].state;
  };
  EXPECT_EQ(state_at({-2.1, 0.1, 0}), FaceState::kReconstructed);
  EXPECT_EQ(state_at({3.5, 0.1, 0}), FaceState::kWeak);    // beyond the wide cameras' images
  EXPECT_EQ(state_at({0.1, 5, 0.6}), FaceState::kUnseen);  // the wall
  // The outer rim of the floor is a boundary: unseen whatever the views.
  const int rim = NearestFace(coverage, {-3.95, 0.05, 0});
  EXPECT_TRUE(coverage.faces[rim].on_hole_border);
  EXPECT_EQ(coverage.faces[rim].state, FaceState::kUnseen);
  const CoverageSummary& s = coverage.summary;
  EXPECT_NEAR(s.reconstructed_area_m2 + s.weak_area_m2 + s.unseen_area_m2, s.total_area_m2, 1e-9);
  EXPECT_GT(s.reconstructed_fraction(), 0.1);
  EXPECT_GT(s.weak_fraction(), 0.05);
  EXPECT_GT(s.unseen_fraction(), 0.05);

  // With a low MVS confidence on every face nothing counts as reconstructed.
  const std::vector<double> low(mesh.triangles.size(), 0.1);
  const CoverageResult doubtful = EvaluateCoverage(mesh, views, options, low);
  EXPECT_DOUBLE_EQ(doubtful.summary.reconstructed_area_m2, 0.0);
  EXPECT_NEAR(doubtful.summary.weak_area_m2,
              coverage.summary.weak_area_m2 + coverage.summary.reconstructed_area_m2, 1e-9);
}

TEST(Coverage, SupportConfidenceFallsAwayFromFusedPoints) {
  const TriangleMesh mesh = FloorGrid(10, 10.0, 0.0);
  PointCloud fused;
  for (double x = -5; x <= 0; x += 0.1) {
    for (double y = -5; y <= 5; y += 0.1) fused.points.emplace_back(x, y, 0.0);
  }
  const std::vector<double> confidence = FaceSupportConfidence(mesh, fused, 0.2);
  const FaceGeometry g = ComputeFaceGeometry(mesh);
  for (std::size_t f = 0; f < g.size(); ++f) {
    if (g.centroids[f].x() < -0.5) {
      EXPECT_DOUBLE_EQ(confidence[f], 1.0);
    } else if (g.centroids[f].x() > 1.0) {
      EXPECT_DOUBLE_EQ(confidence[f], 0.0);
    }
  }
}

TEST(Coverage, RejectsBadInput) {
  TriangleMesh broken = FloorGrid(2, 1.0);
  broken.triangles.emplace_back(0, 1, 99);
  EXPECT_THAT([&] { EvaluateCoverage(broken, {}, {}); },
              ThrowsMessage<InputError>(HasSubstr("inconsistent mesh")));
  const TriangleMesh mesh = FloorGrid(2, 1.0);
  EXPECT_THAT([&] { EvaluateCoverage(mesh, {}, {}, {0.5}); },
              ThrowsMessage<InputError>(HasSubstr("1 face confidences for 8 faces")));
  CoverageOptions bad;
  bad.max_view_angle_deg = 120.0;
  EXPECT_THROW(EvaluateCoverage(mesh, {}, bad), InvalidOptions);
  const CoverageResult empty = EvaluateCoverage(TriangleMesh{}, {}, {});
  EXPECT_EQ(empty.summary.num_faces, 0);
  EXPECT_DOUBLE_EQ(empty.summary.reconstructed_fraction(), 0.0);
}

}  // namespace
}  // namespace mavis::nbv
