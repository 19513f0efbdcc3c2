#include "mavis/cameras/undistortion.h"

#include "mavis/cameras/internal/pinhole_math.h"

namespace mavis {

bool UndistortPoint(const CameraModel& camera, const Eigen::Vector2d& uv,
                    const Eigen::Matrix3d& K_target, const SO3d& R_target_cam,
                    Eigen::Vector2d* uv_target) {
  Eigen::Vector3d p_cam;
  if (!camera.Unproject(uv, &p_cam)) return false;
  const Eigen::Vector3d p_target = R_target_cam * p_cam;
  if (!(p_target.z() > internal::kMinDepth * p_target.norm())) return false;
  const Eigen::Vector3d h = K_target * (p_target / p_target.z());
  *uv_target = h.head<2>() / h.z();
  return uv_target->allFinite();
}

UndistortedPoints UndistortPoints(const CameraModel& camera,
                                  const std::vector<Eigen::Vector2d>& uv_distorted,
                                  const Eigen::Matrix3d& K_target, const SO3d& R_target_cam) {
  UndistortedPoints out;
  out.points.assign(uv_distorted.size(), Eigen::Vector2d::Zero());
  out.valid.assign(uv_distorted.size(), 0);
  for (std::size_t i = 0; i < uv_distorted.size(); ++i) {
    if (UndistortPoint(camera, uv_distorted[i], K_target, R_target_cam, &out.points[i])) {
      out.valid[i] = 1;
      ++out.num_valid;
    } else {
      out.points[i].setZero();
    }
  }
  return out;
}

UndistortionMaps ComputeUndistortionMaps(const CameraModel& camera, const PinholeCamera& target,
                                         const SO3d& R_target_cam) {
  const int w = target.width();
  const int h = target.height();
  UndistortionMaps maps;
  maps.map_x.create(h, w, CV_32FC1);
  maps.map_y.create(h, w, CV_32FC1);
  const Eigen::Matrix3d R_cam_target = R_target_cam.inverse().matrix();
  const Eigen::Vector4d& k = target.intrinsics();
  // Target ray of pixel (u, v) is ((u - cu) / fu, (v - cv) / fv, 1); in the camera frame it is
  // affine in u, so walk along each row instead of multiplying per pixel.
  const Eigen::Vector3d du = R_cam_target.col(0) / k[0];
  std::int64_t num_valid = 0;
  for (int v = 0; v < h; ++v) {
    float* row_x = maps.map_x.ptr<float>(v);
    float* row_y = maps.map_y.ptr<float>(v);
    const Eigen::Vector3d row_start =
        R_cam_target * Eigen::Vector3d(-k[2] / k[0], (v - k[3]) / k[1], 1.0);
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d p_cam = row_start + u * du;
      Eigen::Vector2d uv;
      if (camera.Project(p_cam, &uv)) {
        row_x[u] = static_cast<float>(uv.x());
        row_y[u] = static_cast<float>(uv.y());
        if (camera.InImage(uv)) ++num_valid;
      } else {
        row_x[u] = -1.0f;
        row_y[u] = -1.0f;
      }
    }
  }
  maps.valid_fraction = static_cast<double>(num_valid) / (static_cast<double>(w) * h);
  return maps;
}

}  // namespace mavis
