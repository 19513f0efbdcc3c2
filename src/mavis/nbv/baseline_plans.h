#pragma once

// The hand-designed capture plans the thesis compares its next-best views with (Tables 6.2 and
// 6.3): Grid-Downward, Grid-Multi-Angle, Rectangle-Dense, Rectangle-Sparse and 2-Circles, laid
// out around an axis-aligned box holding the structure. The thesis gives their names and view
// counts (143, 858, 390, 130, 105); the layouts below are the simplest that reproduce those
// counts with the defaults:
//   Grid-Downward     11 x 13 positions over the box grown by grid_margin_m, at
//                     grid_height_above_m above its top, looking straight down;
//   Grid-Multi-Angle  the same grid, six views per position: straight down and five obliques
//                     72 degrees apart, oblique_pitch_deg below the horizon;
//   Rectangle-Dense   a rectangle rectangle_distance_m outside the box, 390 views split evenly
//                     over three heights, each looking inward across the side it faces and
//                     pitched toward the box's mid-height;
//   Rectangle-Sparse  the same rectangle and heights with 130 views;
//   2-Circles         two circles (53 and 52 views) around the box centre at two heights,
//                     each view looking at the box's mid-height axis.
// Views are returned in flight order (a serpentine over the grid, ring after ring).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"

namespace mavis::nbv {

enum class BaselinePlanKind {
  kGridDownward,
  kGridMultiAngle,
  kRectangleDense,
  kRectangleSparse,
  kTwoCircles
};
const char* BaselinePlanName(BaselinePlanKind kind);  // "grid_downward", ...
// Parses the names above; throws InvalidOptions naming the known ones otherwise.
BaselinePlanKind ParseBaselinePlanKind(const std::string& name);
std::vector<BaselinePlanKind> AllBaselinePlanKinds();

struct BaselinePlanOptions {
  Eigen::Vector3d box_min = Eigen::Vector3d(-4.0, -3.0, 0.0);  // the structure, world frame
  Eigen::Vector3d box_max = Eigen::Vector3d(4.0, 3.0, 5.0);
  // Grids.
  int grid_nx = 11;
  int grid_ny = 13;
  double grid_margin_m = 3.0;
  double grid_height_above_m = 4.0;
  double oblique_pitch_deg = 45.0;
  // Rectangles.
  double rectangle_distance_m = 5.0;
  std::vector<double> rectangle_heights_m = {1.5, 4.0, 6.5};
  int rectangle_dense_views = 390;  // in all; a remainder goes to the lower rings
  int rectangle_sparse_views = 130;
  // Two circles.
  double circle_radius_m = 10.0;
  std::vector<double> circle_heights_m = {3.0, 7.0};
  std::vector<int> circle_views = {53, 52};
  void Check() const;
};

struct BaselinePlan {
  BaselinePlanKind kind = BaselinePlanKind::kGridDownward;
  std::vector<SE3d> T_world_cams;  // flight order
  double path_length_m = 0.0;      // through the view positions in order
};

BaselinePlan MakeBaselinePlan(BaselinePlanKind kind, const BaselinePlanOptions& options);

}  // namespace mavis::nbv
