#pragma once

// Robust pose-only optimisation: T_cam_world minimising the Huber-weighted reprojection error
// of known world points, by iteratively reweighted Gauss-Newton / LM on SE3 (right
// perturbation, se3.h tangent order), with outlier rounds (re-solve without the observations
// above outlier_px, as ORB-SLAM's pose optimisation does). Hand-written rather than Ceres: it
// runs every tracked frame and must cost well under a millisecond for a few hundred points.

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"

namespace mavis {

struct PoseObservation {
  Eigen::Vector2d x_normalized = Eigen::Vector2d::Zero();  // z = 1 plane
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
  double sigma_px = 1.0;  // per-observation noise (pyramid level, point uncertainty)
};

struct PoseOptimizerOptions {
  double focal_px = 500.0;
  // Both thresholds apply to the whitened error |error_px| / sigma_px, so they read as pixels
  // for sigma_px = 1 and scale with each observation's sigma (ORB-SLAM's per-level chi^2).
  double huber_px = 2.0;    // Huber threshold
  double outlier_px = 5.0;  // above this after a round: outlier for the next round
  int outlier_rounds = 2;   // re-solves after removing outliers (0: one solve, still classified)
  int max_iterations = 10;  // per round
  int min_inliers = 6;
  void Check() const;
};

struct PoseOptimizerResult {
  bool success = false;
  std::string message;
  SE3d T_cam_world;
  // Of the right perturbation T_cam_world * Exp(delta), delta = [rho; phi], from the inliers'
  // information sum J^T J / sigma^2 (unit weights); m^2, rad^2. Zero unless success.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::vector<char> inlier_mask;
  // Final reprojection error per observation (pixels, not whitened); +inf behind the camera.
  std::vector<double> errors_px;
  int num_inliers = 0;
  int num_iterations = 0;     // over all rounds
  double rms_error_px = 0.0;  // over the inliers
};

PoseOptimizerResult OptimizePose(const SE3d& T_cam_world_initial,
                                 std::span<const PoseObservation> observations,
                                 const PoseOptimizerOptions& options);

// d(x/z, y/z)/d(delta) at delta = 0 of p_cam = T_cam_world * Exp(delta) * point_world, in
// normalised units (multiply by focal_px for pixels); the Jacobian OptimizePose uses, for callers
// that build their own normal equations. The point must be in front of the camera.
Eigen::Matrix<double, 2, 6> ProjectionJacobianRight(const SE3d& T_cam_world,
                                                    const Eigen::Vector3d& point_world);

}  // namespace mavis
