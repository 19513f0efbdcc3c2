#include "mavis/nbv/nbv_planner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/nbv/height_map.h"
#include "nbv_test_meshes.h"

namespace mavis::nbv {
namespace {

using testing::AppendGrid;
using ::testing::HasSubstr;
using testing::TestCamera;
using ::testing::ThrowsMessage;

// A 4 m cube on a 24 m floor, outward normals.
TriangleMesh CubeOnFloor() {
  TriangleMesh mesh = testing::FloorGrid(24, 24.0, 0.0);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  AppendGrid(8, 4.0, {2, 0, 2}, Y, Z, &mesh);
  AppendGrid(8, 4.0, {-2, 0, 2}, Z, Y, &mesh);
  AppendGrid(8, 4.0, {0, 2, 2}, Z, X, &mesh);
  AppendGrid(8, 4.0, {0, -2, 2}, X, Z, &mesh);
  AppendGrid(8, 4.0, {0, 0, 4}, X, Y, &mesh);
  return mesh;
}

std::vector<CameraView> ViewsFromHigh() {
  std::vector<CameraView> views;
  for (const double x : {-3.0, 3.0}) {
    for (const double y : {-3.0, 3.0}) {
      views.push_back(TestCamera(LookAt(Eigen::Vector3d(x, y, 14), Eigen::Vector3d(x, y, 0))));
    }
  }
  return views;
}

NbvPlannerOptions CubeOptions() {
  NbvPlannerOptions options;
  options.region_min = Eigen::Vector3d(-6, -6, -1);
  options.region_max = Eigen::Vector3d(6, 6, 6);
  options.max_views = 8;
  return options;
}

// Unseen wall area of the cube (faces with a horizontal normal).
double UnseenWallArea(const CoverageResult& coverage) {
  double area = 0.0;
  for (std::size_t f = 0; f < coverage.faces.size(); ++f) {
    if (std::abs(coverage.geometry.normals[f].z()) < 0.5 &&
        coverage.faces[f].state == FaceState::kUnseen) {
      area += coverage.geometry.areas_m2[f];
    }
  }
  return area;
}

TEST(NbvPlanner, PlansSafeViewsThatSeeTheWalls) {
  const TriangleMesh mesh = CubeOnFloor();
  const std::vector<CameraView> views = ViewsFromHigh();
  CoverageOptions coverage_options;
  coverage_options.hole_border_rings = 0;
  const CoverageResult before = EvaluateCoverage(mesh, views, coverage_options);
  EXPECT_NEAR(UnseenWallArea(before), 64.0, 1e-6);  // no wall seen from straight above

  const NbvPlannerOptions options = CubeOptions();
  const CameraView camera = TestCamera(SE3d());
  const NbvPlan plan =
      PlanNextBestViews(mesh, before, views, camera, Eigen::Vector3d(-3, -3, 14), options);
  ASSERT_EQ(plan.status, PlanStatus::kOk) << plan.message;
  ASSERT_FALSE(plan.views.empty());
  EXPECT_LE(static_cast<int>(plan.views.size()), options.max_views);
  EXPECT_GT(plan.expected_gain_m2, 0.0);
  ASSERT_FALSE(plan.plane_heights_m.empty());
  EXPECT_NEAR(plan.plane_heights_m.front(), 4.0 + options.top_plane_above_m, 1e-9);
  for (std::size_t i = 1; i < plan.plane_heights_m.size(); ++i) {
    EXPECT_LT(plan.plane_heights_m[i], plan.plane_heights_m[i - 1]);
    EXPECT_GE(plan.plane_heights_m[i], options.ground_z_m + options.min_clearance_m);
  }

  // Every view keeps the safety margin above the model, and planes are visited high to low.
  const HeightMap height_map(mesh, options.height_map_cell_m, options.ground_z_m);
  for (std::size_t i = 0; i < plan.views.size(); ++i) {
    const Eigen::Vector3d p = plan.views[i].T_world_cam.translation();
    EXPECT_LE(height_map.MaxHeightNear(p.x(), p.y(), options.candidates.safety_radius_m) +
                  options.candidates.safety_margin_m,
              p.z() + 1e-9);
    if (i > 0) {
      EXPECT_LE(plan.views[i].plane_z_m, plan.views[i - 1].plane_z_m);
    }
  }
  // The path between the views stays above the model (the first leg starts at the given
  // start, which is itself clear here).
  for (std::size_t i = 1; i < plan.path_world.size(); ++i) {
    EXPECT_TRUE(height_map.SegmentClear(plan.path_world[i - 1], plan.path_world[i],
                                        options.candidates.safety_radius_m,
                                        options.candidates.safety_margin_m - 1e-9))
        << "leg " << i;
  }
  EXPECT_GT(plan.path_length_m, 0.0);

  // Flying the plan: most of the walls get seen.
  std::vector<CameraView> after_views = views;
  for (const PlannedView& v : plan.views) after_views.push_back(WithPose(camera, v.T_world_cam));
  const CoverageResult after = EvaluateCoverage(mesh, after_views, coverage_options);
  EXPECT_LT(UnseenWallArea(after), 0.25 * 64.0);
  EXPECT_GT(after.summary.reconstructed_fraction(), before.summary.reconstructed_fraction());
}

TEST(NbvPlanner, GeometryCriterionAlsoCoversTheWalls) {
  const TriangleMesh mesh = CubeOnFloor();
  const std::vector<CameraView> views = ViewsFromHigh();
  const CoverageResult before =
      EvaluateCoverage(mesh, views, CoverageOptions{.hole_border_rings = 0});
  NbvPlannerOptions options = CubeOptions();
  options.selection.criterion = SelectionCriterion::kGeometry;
  const CameraView camera = TestCamera(SE3d());
  const NbvPlan plan =
      PlanNextBestViews(mesh, before, views, camera, Eigen::Vector3d(0, 0, 14), options);
  ASSERT_EQ(plan.status, PlanStatus::kOk) << plan.message;
  std::vector<CameraView> after_views = views;
  for (const PlannedView& v : plan.views) after_views.push_back(WithPose(camera, v.T_world_cam));
  const CoverageResult after =
      EvaluateCoverage(mesh, after_views, CoverageOptions{.hole_border_rings = 0});
  EXPECT_LT(UnseenWallArea(after), 0.25 * 64.0);
}

TEST(NbvPlanner, SameInputSamePlan) {
  const TriangleMesh mesh = CubeOnFloor();
  const std::vector<CameraView> views = ViewsFromHigh();
  const CoverageResult coverage = EvaluateCoverage(mesh, views, {});
  const NbvPlan a = PlanNextBestViews(mesh, coverage, views, TestCamera(SE3d()),
                                      Eigen::Vector3d(0, 0, 14), CubeOptions());
  NbvPlannerOptions one_thread = CubeOptions();
  one_thread.num_threads = 1;
  const NbvPlan b = PlanNextBestViews(mesh, coverage, views, TestCamera(SE3d()),
                                      Eigen::Vector3d(0, 0, 14), one_thread);
  ASSERT_EQ(a.views.size(), b.views.size());
  for (std::size_t i = 0; i < a.views.size(); ++i) {
    EXPECT_TRUE(
        (a.views[i].T_world_cam.translation() - b.views[i].T_world_cam.translation()).norm() <
        1e-12);
  }
}

TEST(NbvPlanner, EmptyModelIsAStatusNotACrash) {
  const NbvPlan plan = PlanNextBestViews(TriangleMesh{}, CoverageResult{}, {}, TestCamera(SE3d()),
                                         Eigen::Vector3d::Zero(), CubeOptions());
  EXPECT_EQ(plan.status, PlanStatus::kEmptyModel);
  EXPECT_THAT(plan.message, HasSubstr("no faces"));
  EXPECT_TRUE(plan.views.empty());
}

TEST(NbvPlanner, PlaneBelowTheGroundIsRejected) {
  const TriangleMesh mesh = CubeOnFloor();
  const CoverageResult coverage = EvaluateCoverage(mesh, ViewsFromHigh(), {});
  NbvPlannerOptions options = CubeOptions();
  options.plane_heights_m = {6.0, -1.0};
  EXPECT_THAT(
      [&] {
        PlanNextBestViews(mesh, coverage, ViewsFromHigh(), TestCamera(SE3d()),
                          Eigen::Vector3d::Zero(), options);
      },
      ThrowsMessage<InvalidOptions>(HasSubstr("plane_heights_m[1] = -1 m is below the ground")));
}

TEST(NbvPlanner, NoCandidateViewIsReported) {
  // One plane, 0.5 m over the roof: closer than the safety margin everywhere over the cube, and
  // candidates may not leave the cube's footprint.
  const TriangleMesh mesh = CubeOnFloor();
  const CoverageResult coverage = EvaluateCoverage(mesh, ViewsFromHigh(), {});
  NbvPlannerOptions options = CubeOptions();
  options.region_min = Eigen::Vector3d(-1.5, -1.5, -1);
  options.region_max = Eigen::Vector3d(1.5, 1.5, 6);
  options.candidate_margin_m = 0.0;
  options.plane_heights_m = {4.5};
  const NbvPlan plan = PlanNextBestViews(mesh, coverage, ViewsFromHigh(), TestCamera(SE3d()),
                                         Eigen::Vector3d::Zero(), options);
  EXPECT_EQ(plan.status, PlanStatus::kNoCandidates);
  EXPECT_THAT(plan.message, HasSubstr("no candidate view"));
}

TEST(NbvPlanner, CoverageOfAnotherModelIsAnInputError) {
  const TriangleMesh mesh = CubeOnFloor();
  const CoverageResult other = EvaluateCoverage(testing::FloorGrid(2, 1.0), {}, {});
  EXPECT_THAT(
      [&] {
        PlanNextBestViews(mesh, other, {}, TestCamera(SE3d()), Eigen::Vector3d::Zero(),
                          CubeOptions());
      },
      ThrowsMessage<InputError>(HasSubstr("coverage of 8 faces")));
}

}  // namespace
}  // namespace mavis::nbv
