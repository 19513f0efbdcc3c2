#include "mavis/nbv/baseline_plans.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::nbv {
namespace {

Eigen::Vector3d Axis(const SE3d& T_world_cam) {
  return T_world_cam.rotation() * Eigen::Vector3d::UnitZ();
}

bool InsideXy(const Eigen::Vector3d& p, const BaselinePlanOptions& o) {
  return p.x() > o.box_min.x() && p.x() < o.box_max.x() && p.y() > o.box_min.y() &&
         p.y() < o.box_max.y();
}

TEST(BaselinePlans, ViewCountsOfTheThesis) {
  const BaselinePlanOptions options;
  EXPECT_EQ(MakeBaselinePlan(BaselinePlanKind::kGridDownward, options).T_world_cams.size(), 143u);
  EXPECT_EQ(MakeBaselinePlan(BaselinePlanKind::kGridMultiAngle, options).T_world_cams.size(), 858u);
  EXPECT_EQ(MakeBaselinePlan(BaselinePlanKind::kRectangleDense, options).T_world_cams.size(), 390u);
  EXPECT_EQ(MakeBaselinePlan(BaselinePlanKind::kRectangleSparse, options).T_world_cams.size(),
            130u);
  EXPECT_EQ(MakeBaselinePlan(BaselinePlanKind::kTwoCircles, options).T_world_cams.size(), 105u);
}

TEST(BaselinePlans, GridsLookDownFromAboveTheBox) {
  const BaselinePlanOptions o;
  const BaselinePlan down = MakeBaselinePlan(BaselinePlanKind::kGridDownward, o);
  for (const SE3d& T : down.T_world_cams) {
    EXPECT_NEAR(T.translation().z(), o.box_max.z() + o.grid_height_above_m, 1e-12);
    EXPECT_NEAR(Axis(T).z(), -1.0, 1e-9);
    EXPECT_GE(T.translation().x(), o.box_min.x() - o.grid_margin_m - 1e-9);
    EXPECT_LE(T.translation().x(), o.box_max.x() + o.grid_margin_m + 1e-9);
  }
  // Serpentine: consecutive positions are one grid step apart.
  const double step_x = (o.box_max.x() - o.box_min.x() + 2 * o.grid_margin_m) / (o.grid_nx - 1);
  const double step_y = (o.box_max.y() - o.box_min.y() + 2 * o.grid_margin_m) / (o.grid_ny - 1);
  for (std::size_t i = 1; i < down.T_world_cams.size(); ++i) {
    const double d =
        (down.T_world_cams[i].translation() - down.T_world_cams[i - 1].translation()).norm();
    EXPECT_TRUE(std::abs(d - step_x) < 1e-9 || std::abs(d - step_y) < 1e-9) << i << ": " << d;
  }
  const BaselinePlan multi = MakeBaselinePlan(BaselinePlanKind::kGridMultiAngle, o);
  int nadir = 0;
  for (const SE3d& T : multi.T_world_cams) {
    const Eigen::Vector3d axis = Axis(T);
    if (axis.z() < -0.999) {
      ++nadir;
    } else {
      EXPECT_NEAR(std::asin(-axis.z()) * 180.0 / M_PI, o.oblique_pitch_deg, 1e-9);
    }
  }
  EXPECT_EQ(nadir, 143);
}

TEST(BaselinePlans, RectanglesAndCirclesLookAtTheStructure) {
  const BaselinePlanOptions o;
  const Eigen::Vector3d center = 0.5 * (o.box_min + o.box_max);
  for (const BaselinePlanKind kind :
       {BaselinePlanKind::kRectangleDense, BaselinePlanKind::kRectangleSparse}) {
    for (const SE3d& T : MakeBaselinePlan(kind, o).T_world_cams) {
      const Eigen::Vector3d p = T.translation();
      EXPECT_FALSE(InsideXy(p, o));
      // On the rectangle: distance_m outside the box along x or y.
      const double dx = std::max(o.box_min.x() - p.x(), p.x() - o.box_max.x());
      const double dy = std::max(o.box_min.y() - p.y(), p.y() - o.box_max.y());
      EXPECT_NEAR(std::max(dx, dy), o.rectangle_distance_m, 1e-9);
      // The optical axis points toward the box and toward its mid-height.
      const Eigen::Vector3d axis = Axis(T);
      EXPECT_GT(axis.head<2>().dot((center - p).head<2>()), 0.0);
      const double s = std::max(dx, dy) / axis.head<2>().norm();
      EXPECT_NEAR(p.z() + s * axis.z(), center.z(), 1e-6);
    }
  }
  const BaselinePlan circles = MakeBaselinePlan(BaselinePlanKind::kTwoCircles, o);
  for (const SE3d& T : circles.T_world_cams) {
    const Eigen::Vector3d to_center = (center - T.translation()).normalized();
    EXPECT_NEAR(Axis(T).dot(to_center), 1.0, 1e-9);
    EXPECT_NEAR((T.translation() - center).head<2>().norm(), o.circle_radius_m, 1e-9);
  }
  EXPECT_GT(circles.path_length_m, 2 * 2 * M_PI * o.circle_radius_m * 0.95);
}

TEST(BaselinePlans, NamesAndBadOptions) {
  for (const BaselinePlanKind kind : AllBaselinePlanKinds()) {
    EXPECT_EQ(ParseBaselinePlanKind(BaselinePlanName(kind)), kind);
  }
  EXPECT_THAT([] { ParseBaselinePlanKind("spiral"); },
              ::testing::ThrowsMessage<InvalidOptions>(::testing::HasSubstr("two_circles")));
  BaselinePlanOptions bad;
  bad.box_max = bad.box_min;
  EXPECT_THROW(MakeBaselinePlan(BaselinePlanKind::kTwoCircles, bad), InvalidOptions);
  bad = {};
  bad.circle_views = {10};
  EXPECT_THROW(MakeBaselinePlan(BaselinePlanKind::kTwoCircles, bad), InvalidOptions);
}

}  // namespace
}  // namespace mavis::nbv
