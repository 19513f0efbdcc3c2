#pragma once

// Essential matrix: the two-view constraint x2^T E x1 = 0 between calibrated bearings, with
// x2 = R_2_1 x1 + t_2_1 (camera-2 coordinates of a camera-1 point) and E = [t_2_1]x R_2_1.
//
// Inputs are normalised image coordinates (the z = 1 plane: CameraModel::Unproject divided by
// z), so a pixel threshold becomes threshold_px / focal_px. The minimal solver is the five-point
// method (Nister 2004, in the Stewenius Groebner-basis form); RANSAC uses the Sampson distance.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/ransac.h"
#include "mavis/geometry/se3.h"

namespace mavis {

// Up to 10 essential matrices through exactly five correspondences (MAVIS_CHECK on the count).
std::vector<Eigen::Matrix3d> EssentialFivePoint(std::span<const Eigen::Vector2d> x1,
                                                std::span<const Eigen::Vector2d> x2);

// First-order geometric (Sampson) distance squared, in normalised units squared.
double SampsonDistanceSquared(const Eigen::Matrix3d& E, const Eigen::Vector2d& x1,
                              const Eigen::Vector2d& x2);

struct EssentialOptions {
  double max_error_px = 1.5;  // Sampson distance bound, pixels
  double focal_px = 500.0;    // converts pixels to normalised units
  RansacOptions ransac{};     // threshold is set from max_error_px / focal_px
  void Check() const;
};

using EssentialResult = RansacResult<Eigen::Matrix3d>;

// Robust E from n >= 5 correspondences: five-point RANSAC on the Sampson distance; the
// refinement (local optimisation and final polish) is the eight-point fit on the inliers
// projected onto the essential manifold, then Levenberg-Marquardt on the Sampson residuals.
// E has unit Frobenius norm. Fewer, non-finite or degenerate data: success = false and a
// message.
EssentialResult EstimateEssential(std::span<const Eigen::Vector2d> x1,
                                  std::span<const Eigen::Vector2d> x2,
                                  const EssentialOptions& options);

// The relative pose in E: of the four (R, t) decompositions the one that puts most of the
// masked correspondences in front of both cameras (midpoint triangulation); an empty mask
// means all. |t_2_1| = 1. success = false when no point is in front under any of the four.
struct RelativePose {
  bool success = false;
  SE3d T_2_1;
  std::vector<char> in_front_mask;  // masked correspondences in front of both cameras
  int num_in_front = 0;
};
RelativePose RecoverRelativePose(const Eigen::Matrix3d& E, std::span<const Eigen::Vector2d> x1,
                                 std::span<const Eigen::Vector2d> x2, std::span<const char> mask);

}  // namespace mavis
