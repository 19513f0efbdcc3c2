#pragma once

// Triangulation of a point seen by two or more calibrated views, with its covariance.
//
// Linear (DLT, homogeneous SVD) start, then Gauss-Newton on the reprojection error in all views;
// the 3x3 covariance is (J^T J)^-1 sigma^2 with pixel noise sigma_px (thesis: sigma^2 =
// DETECT_ERR_VAR = 2 px^2). Rejections say why: too small an angle, behind a camera, too large
// a reprojection error.

#include <span>
#include <string_view>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"

namespace mavis {

enum class TriangulationStatus {
  kOk,
  kTooFewViews,
  kDegenerate,
  kSmallAngle,
  kBehindCamera,
  kLargeError
};
std::string_view ToString(TriangulationStatus status);

struct TriangulationOptions {
  double focal_px = 500.0;
  double sigma_px = 1.414;     // pixel noise for the covariance
  double min_angle_deg = 1.0;  // the largest angle between any two rays must reach this
  double max_error_px = 4.0;   // every view's reprojection error after refinement
  int max_iterations = 5;      // Gauss-Newton; 0 keeps the DLT point
  void Check() const;
};

struct TriangulatedPoint {
  TriangulationStatus status = TriangulationStatus::kTooFewViews;
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // m^2
  double max_angle_deg = 0.0;
  double max_error_px = 0.0;
  bool ok() const { return status == TriangulationStatus::kOk; }
};

// T_cam_world[i] observes x_normalized[i] (z = 1 plane). The status is the first failing check
// of: at least two views; a single well-defined DLT point (not two coincident rays, not at
// infinity); max_angle_deg (between the observed rays) >= min_angle_deg; in front of every
// camera; max_error_px <= max_error_px. point_world, max_angle_deg and max_error_px are filled as
// far as the checks got; the covariance whenever the point is in front of all cameras.
TriangulatedPoint TriangulatePoint(std::span<const SE3d> T_cam_world,
                                   std::span<const Eigen::Vector2d> x_normalized,
                                   const TriangulationOptions& options);

// Angle at `point` between the rays from two camera centres, degrees.
double TriangulationAngleDeg(const Eigen::Vector3d& center_a, const Eigen::Vector3d& center_b,
                             const Eigen::Vector3d& point);

}  // namespace mavis
