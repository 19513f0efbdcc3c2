#pragma once

// Pose of one camera against the shared map (CoSLAM's intraCamEstimate + the Mahalanobis gate
// of poseUpdate, thesis notes 3.2 step 3): robust pose-only optimisation from the predicted
// pose, PnP-RANSAC when that fails (a bad prediction, a fast turn), then the covariance-aware
// gate: an observation m of point M (covariance Sigma_M) is an inlier when
//   d^2 = r^T S^-1 r <= gate^2,  S = J_M Sigma_M J_M^T + J_T Sigma_T J_T^T + sigma^2 I,
// with r the reprojection residual, J_T the Jacobian in the pose's right perturbation and
// Sigma_T the pose covariance of the optimisation. The pose is refined once more on the gated
// inliers. Pixels, T_world_cam, metres.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/cameras/camera_model.h"
#include "mavis/coslam/reprojection_check.h"
#include "mavis/geometry/se3.h"

namespace mavis::coslam {

struct CameraPoseOptions {
  double pixel_variance = 10.0;  // sigma^2 of S, px^2
  double gate = 2.0;             // Mahalanobis gate
  double pnp_max_error_px = 4.0;
  int min_inliers = 12;
  // Pose-only optimisation from the prediction is kept when at least this fraction of the
  // correspondences are its inliers; else PnP-RANSAC starts over.
  double min_inlier_ratio = 0.5;
  std::uint64_t seed = 1;

  void Check() const;  // throws InvalidOptions naming the field
};

struct PoseCorrespondence {
  PointEstimate point;
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
};

struct CameraPoseResult {
  bool success = false;
  std::string message;  // why not
  SE3d T_world_cam;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // of T_cam_world
  std::vector<char> inlier_mask;  // the Mahalanobis gate, one per correspondence
  int num_inliers = 0;
  double rms_px = 0.0;  // over the inliers
  bool used_pnp = false;
};

// The gate's distance for one correspondence under a pose with covariance (of the right
// perturbation of T_cam_world); nullopt when the point does not project.
std::optional<double> MahalanobisWithPose(const CameraModel& camera, const SE3d& T_world_cam,
                                          const Eigen::Matrix<double, 6, 6>& pose_covariance,
                                          const PoseCorrespondence& c, double pixel_variance);

CameraPoseResult EstimateCameraPose(const CameraModel& camera, const SE3d& T_world_cam_predicted,
                                    std::span<const PoseCorrespondence> correspondences,
                                    const CameraPoseOptions& options);

// Mean focal length of a camera (pixels), 1 when it has no intrinsics.
double MeanFocalPx(const CameraModel& camera);

}  // namespace mavis::coslam
