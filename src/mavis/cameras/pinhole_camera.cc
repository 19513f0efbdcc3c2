#include "mavis/cameras/pinhole_camera.h"

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/cameras/internal/pinhole_math.h"

namespace mavis {

PinholeCamera::PinholeCamera(const Eigen::Vector4d& intrinsics, int width, int height)
    : intrinsics_(intrinsics), width_(width), height_(height) {
  internal::CheckPinholeIntrinsics("pinhole", intrinsics_, width_, height_);
}

PinholeCamera PinholeCamera::FromK(const Eigen::Matrix3d& K, int width, int height) {
  if (K(0, 1) != 0.0 || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0) {
    throw InvalidOptions(fmt::format(
        "pinhole: camera matrix must be [fu 0 cu; 0 fv cv; 0 0 1], got rows [{} {} {}; {} {} "
        "{}; {} {} {}]",
        K(0, 0), K(0, 1), K(0, 2), K(1, 0), K(1, 1), K(1, 2), K(2, 0), K(2, 1), K(2, 2)));
  }
  return PinholeCamera(Eigen::Vector4d(K(0, 0), K(1, 1), K(0, 2), K(1, 2)), width, height);
}

CameraParameters PinholeCamera::parameters() const {
  return internal::PinholeParameters("none", intrinsics_, nullptr, width_, height_);
}

bool PinholeCamera::Project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                            Eigen::Matrix<double, 2, 3>* J_uv_p) const {
  return ProjectWithIntrinsicsJacobian(p_cam, uv, J_uv_p, nullptr);
}

bool PinholeCamera::ProjectWithIntrinsicsJacobian(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                                                  Eigen::Matrix<double, 2, 3>* J_uv_p,
                                                  IntrinsicsJacobian* J_uv_intrinsics) const {
  Eigen::Vector2d xn;
  if (!internal::NormalisePoint(p_cam, &xn, J_uv_p)) return false;
  internal::ApplyIntrinsics(intrinsics_, xn, uv, J_uv_p);
  if (J_uv_intrinsics != nullptr) {
    *J_uv_intrinsics << xn.x(), 0.0, 1.0, 0.0, 0.0, xn.y(), 0.0, 1.0;
  }
  return true;
}

bool PinholeCamera::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* p_cam_z1) const {
  *p_cam_z1 << internal::RemoveIntrinsics(intrinsics_, uv), 1.0;
  return p_cam_z1->allFinite();
}

Eigen::Matrix3d PinholeCamera::K() const { return internal::CameraMatrix(intrinsics_); }

}  // namespace mavis
