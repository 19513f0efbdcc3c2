#pragma once

// PnP: the pose of a calibrated camera from 2D-3D correspondences. Minimal solver P3P in
// Grunert's formulation (as reviewed by Haralick et al., IJCV 1994): the depth ratios of the
// three cosine-law equations by a quartic (resultant of two conics), Newton-polished depths,
// then the rigid alignment of the three points. RANSAC on reprojection error in pixels, then
// the robust pose-only refinement of pose_optimizer.h on the inliers.

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/ransac.h"
#include "mavis/geometry/se3.h"

namespace mavis {

// Up to four poses T_cam_world through three bearings (unit or normalised (x, y, 1)) of three
// world points, each with all three points in front. Empty for collinear points or bad input.
std::vector<SE3d> SolveP3P(const std::array<Eigen::Vector3d, 3>& bearings,
                           const std::array<Eigen::Vector3d, 3>& points_world);

struct PnpOptions {
  double focal_px = 500.0;
  double max_error_px = 4.0;  // reprojection error bound
  int min_inliers = 12;
  bool refine = true;  // robust pose-only optimisation on the inliers, then re-classify
  RansacOptions ransac{};
  void Check() const;
};

struct PnpResult {
  bool success = false;
  std::string message;
  SE3d T_cam_world;
  std::vector<char> inlier_mask;
  int num_inliers = 0;
  int num_iterations = 0;
  double rms_error_px = 0.0;  // over the inliers
};

// x_normalized[i] (z = 1 plane) <-> points_world[i]; n >= 4.
PnpResult EstimatePnp(std::span<const Eigen::Vector2d> x_normalized,
                      std::span<const Eigen::Vector3d> points_world, const PnpOptions& options);

}  // namespace mavis
