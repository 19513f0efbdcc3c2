#include "mavis/coslam/camera_pose_estimator.h"

#include <cmath>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "mavis/base/errors.h"
#include "mavis/geometry/pnp.h"
#include "mavis/geometry/pose_optimizer.h"
#include "mavis/geometry/so3.h"

namespace mavis::coslam {
namespace {

struct Prepared {
  std::vector<Eigen::Vector2d> xn;
  std::vector<Eigen::Vector3d> points;
  std::vector<int> index;  // into the correspondences
};

PoseOptimizerResult Optimize(const SE3d& T_cam_world, const Prepared& p, double focal_px,
                             const CameraPoseOptions& o, int outlier_rounds) {
  std::vector<PoseObservation> obs(p.xn.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    obs[i].x_normalized = p.xn[i];
    obs[i].point_world = p.points[i];
    obs[i].sigma_px = std::sqrt(o.pixel_variance);
  }
  PoseOptimizerOptions po;
  po.focal_px = focal_px;
  // Thresholds on the whitened error: 1 and gate sigma.
  po.huber_px = 1.0;
  po.outlier_px = o.gate;
  po.outlier_rounds = outlier_rounds;
  po.max_iterations = 10;
  po.min_inliers = std::max(6, o.min_inliers / 2);
  return OptimizePose(T_cam_world, obs, po);
}

}  // namespace

void CameraPoseOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(pixel_variance, 0.0);
  MAVIS_CHECK_OPTION_GT(gate, 0.0);
  MAVIS_CHECK_OPTION_GT(pnp_max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_inliers, 4);
  MAVIS_CHECK_OPTION_GE(min_inlier_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(min_inlier_ratio, 1.0);
}

double MeanFocalPx(const CameraModel& camera) {
  const CameraParameters p = camera.parameters();
  if (p.intrinsics.size() >= 2) return 0.5 * (p.intrinsics[0] + p.intrinsics[1]);
  return 1.0;
}

std::optional<double> MahalanobisWithPose(const CameraModel& camera, const SE3d& T_world_cam,
                                          const Eigen::Matrix<double, 6, 6>& pose_covariance,
                                          const PoseCorrespondence& c, double pixel_variance) {
  const SE3d T_cam_world = T_world_cam.inverse();
  const Eigen::Matrix3d R = T_cam_world.rotation().matrix();
  const Eigen::Vector3d p_cam = T_cam_world * c.point.p_world;
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J_cam;
  if (!camera.Project(p_cam, &uv, &J_cam)) return std::nullopt;
  // Right perturbation T Exp([rho; phi]) p ~ T (p + rho + phi x p).
  Eigen::Matrix<double, 3, 6> J_pose;
  J_pose.leftCols<3>() = R;
  J_pose.rightCols<3>() = -R * SO3d::Hat(c.point.p_world);
  const Eigen::Matrix<double, 2, 3> J_point = J_cam * R;
  const Eigen::Matrix<double, 2, 6> J_T = J_cam * J_pose;
  const Eigen::Matrix2d S = J_point * c.point.covariance * J_point.transpose() +
                            J_T * pose_covariance * J_T.transpose() +
                            pixel_variance * Eigen::Matrix2d::Identity();
  const Eigen::Vector2d r = c.uv_px - uv;
  if (!(S.determinant() > 0.0) || !r.allFinite()) return std::nullopt;
  return std::sqrt(r.dot(S.ldlt().solve(r)));
}

CameraPoseResult EstimateCameraPose(const CameraModel& camera, const SE3d& T_world_cam_predicted,
                                    std::span<const PoseCorrespondence> correspondences,
                                    const CameraPoseOptions& options) {
  options.Check();
  CameraPoseResult out;
  const int n = static_cast<int>(correspondences.size());
  out.inlier_mask.assign(n, 0);
  if (n < options.min_inliers) {
    out.message = fmt::format("{} map points in view, need {}", n, options.min_inliers);
    return out;
  }
  const double focal_px = MeanFocalPx(camera);
  Prepared prep;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d ray;
    if (!camera.Unproject(correspondences[i].uv_px, &ray)) continue;
    prep.xn.push_back(ray.head<2>() / ray.z());
    prep.points.push_back(correspondences[i].point.p_world);
    prep.index.push_back(i);
  }

  PoseOptimizerResult opt = Optimize(T_world_cam_predicted.inverse(), prep, focal_px, options, 2);
  const bool prediction_ok =
      opt.success && opt.num_inliers >= options.min_inliers &&
      opt.num_inliers >= options.min_inlier_ratio * static_cast<double>(prep.xn.size());
  if (!prediction_ok) {
    PnpOptions pnp;
    pnp.focal_px = focal_px;
    pnp.max_error_px = options.pnp_max_error_px;
    pnp.min_inliers = options.min_inliers;
    pnp.ransac.seed = options.seed;
    pnp.ransac.max_iterations = 300;
    const PnpResult r = EstimatePnp(prep.xn, prep.points, pnp);
    if (!r.success) {
      out.message = fmt::format("pose lost: optimisation {} inliers of {}, PnP: {}",
                                opt.num_inliers, prep.xn.size(), r.message);
      return out;
    }
    out.used_pnp = true;
    opt = Optimize(r.T_cam_world, prep, focal_px, options, 2);
    if (!opt.success) {
      out.message = fmt::format("pose lost after PnP: {}", opt.message);
      return out;
    }
  }

  // The gate with the pose covariance, then one more solve on the gated set.
  const SE3d T_world_cam = opt.T_cam_world.inverse();
  std::vector<char> gated(n, 0);
  Prepared inliers;
  for (std::size_t k = 0; k < prep.xn.size(); ++k) {
    const int i = prep.index[k];
    const std::optional<double> d = MahalanobisWithPose(camera, T_world_cam, opt.covariance,
                                                        correspondences[i], options.pixel_variance);
    if (d && *d <= options.gate) {
      gated[i] = 1;
      inliers.xn.push_back(prep.xn[k]);
      inliers.points.push_back(prep.points[k]);
      inliers.index.push_back(i);
    }
  }
  if (static_cast<int>(inliers.xn.size()) < options.min_inliers) {
    out.message = fmt::format("{} gated inliers, need {}", inliers.xn.size(), options.min_inliers);
    return out;
  }
  const PoseOptimizerResult final_opt = Optimize(opt.T_cam_world, inliers, focal_px, options, 0);
  if (!final_opt.success) {
    out.message = fmt::format("final pose solve failed: {}", final_opt.message);
    return out;
  }
  out.success = true;
  out.T_world_cam = final_opt.T_cam_world.inverse();
  out.covariance = final_opt.covariance;
  out.inlier_mask = std::move(gated);
  out.num_inliers = static_cast<int>(inliers.xn.size());
  out.rms_px = final_opt.rms_error_px;
  return out;
}

}  // namespace mavis::coslam
