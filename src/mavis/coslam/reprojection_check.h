#pragma once

// Covariance-aware reprojection tests and the sequential point refinement of CoSLAM (thesis notes
// 3.2 steps 3 and 5). A map point M with 3x3 covariance Sigma projects to m_hat = pi(M) with
// image covariance S = J Sigma J^T + sigma^2 I (J = d pi / d M); an observation m is consistent
// if its Mahalanobis distance sqrt((m - m_hat)^T S^-1 (m - m_hat)) is within a gate:
//  - pose estimation: sigma^2 = 10 px^2, gate 2 (6 in the frames after a group merge);
//  - classification (static test): sigma^2 = pixel var 12 (3 in the thesis fork), gate 1.
// An inlier then refines M by one EKF update (seqTriangulate):
//   G = Sigma J^T S^-1;  M <- M + G (m - pi(M));  Sigma <- Sigma - G J Sigma.

#include <optional>
#include <span>

#include <Eigen/Core>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"

namespace mavis::coslam {

struct PointEstimate {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // m^2
};

struct PointView {
  const CameraModel* camera = nullptr;
  SE3d T_world_cam;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // pixels
};

// The Mahalanobis reprojection distance of one view, or nullopt when the point does not project
// (behind the camera, outside the model) or S is singular.
std::optional<double> MahalanobisReprojection(const PointEstimate& point, const PointView& view,
                                              double pixel_variance);

// The static test of the classification: true if every view projects and is within the gate.
bool IsStaticConsistent(const PointEstimate& point, std::span<const PointView> views,
                        double pixel_variance = 12.0, double gate = 1.0);

// One sequential EKF update of the point by one view. Returns false (point untouched) when the
// view does not project or fails the gate.
bool RefinePointSequential(const PointView& view, double pixel_variance, double gate,
                           PointEstimate* point);

}  // namespace mavis::coslam
