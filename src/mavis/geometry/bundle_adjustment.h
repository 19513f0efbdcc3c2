#pragma once

// Bundle adjustment on Ceres: camera poses T_cam_world (free or fixed) and 3D points, from
// observations in normalised coordinates (intrinsics fixed; the residual is scaled to pixels by
// focal_px / sigma_px), with a Huber loss. Optional pose priors (position and rotation sigmas)
// give the known-pose mode of SfM (vehicle poses from SLAM or ground truth). Used by slam's local
// BA (recent keyframes free, older ones fixed), recon's incremental SfM and coslam.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"

namespace mavis {

struct BundleObservation {
  int pose_index = 0;
  int point_index = 0;
  Eigen::Vector2d x_normalized = Eigen::Vector2d::Zero();
  double sigma_px = 1.0;
};

struct PosePrior {
  int pose_index = 0;
  SE3d T_cam_world;
  double sigma_position_m = 0.01;      // on the camera centre
  double sigma_rotation_rad = 0.0017;  // about 0.1 deg
};

struct BundleProblem {
  std::vector<SE3d> T_cam_world;
  std::vector<char> pose_fixed;  // same length as T_cam_world (empty: none fixed)
  std::vector<Eigen::Vector3d> points_world;
  std::vector<char> point_fixed;  // same length as points_world (empty: none fixed)
  std::vector<BundleObservation> observations;
  std::vector<PosePrior> pose_priors;
};

struct BundleOptions {
  double focal_px = 500.0;
  double huber_px = 2.0;
  int max_iterations = 30;
  int num_threads = 1;
  double function_tolerance = 1e-6;
  // With no fixed pose, no fixed point and no prior the gauge (7 dof) is free; true then holds
  // the first observed pose fixed and the second one's camera centre (its rotation stays free),
  // which fixes position, orientation and scale (and, beyond the gauge, that centre).
  bool fix_gauge_if_free = true;
  void Check() const;
};

struct BundleReport {
  bool success = false;
  std::string message;  // Ceres' brief report, or why the problem was rejected
  int num_residuals = 0;
  int num_iterations = 0;
  // Pixel reprojection errors (not whitened) over the observations in front of their camera.
  double initial_rms_px = 0.0;
  double final_rms_px = 0.0;
  double time_s = 0.0;
  // Reprojection error (pixels) of every observation after the solve, in input order; +inf
  // behind the camera. The input's errors when the solve failed (the problem is then unchanged).
  std::vector<double> errors_px;
};

// Adjusts *problem in place. Bad indices, NaN inputs, sizes that do not match: MAVIS_CHECK (a
// bug of the caller), never a silent skip. Poses and points without observations (or priors)
// are left as they are. Solver: DENSE_SCHUR up to 40 free poses, SPARSE_SCHUR above
// (SuiteSparse, else Eigen's sparse Cholesky). With num_threads > 1 Ceres may sum in another
// order: results agree to rounding, not bit for bit.
BundleReport AdjustBundle(BundleProblem* problem, const BundleOptions& options);

}  // namespace mavis
