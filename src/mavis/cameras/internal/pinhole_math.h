#pragma once

// Pieces shared by the pinhole-based camera models: the z = 1 normalisation with its Jacobian,
// the intrinsics (fu, fv, cu, cv) both ways, projection and unprojection through a model's
// distortion of normalised coordinates, and the checks every constructor runs on its parameters.

#include <string>
#include <string_view>

#include <Eigen/Core>

#include "mavis/cameras/camera_model.h"

namespace mavis::internal {

// Points closer to the camera plane than this are not projected (CameraModel::Project).
inline constexpr double kMinDepth = 1e-9;

// (x/z, y/z) and, when J is not null, its derivative with respect to p. False for z <= kMinDepth.
inline bool NormalisePoint(const Eigen::Vector3d& p, Eigen::Vector2d* xn,
                           Eigen::Matrix<double, 2, 3>* J) {
  if (!(p.z() > kMinDepth)) return false;  // also rejects NaN
  const double inv_z = 1.0 / p.z();
  xn->x() = p.x() * inv_z;
  xn->y() = p.y() * inv_z;
  if (J != nullptr) {
    *J << inv_z, 0.0, -xn->x() * inv_z, 0.0, inv_z, -xn->y() * inv_z;
  }
  return true;
}

// uv = (fu xd + cu, fv yd + cv) of normalised (distorted) coordinates xd. J, when not null, holds
// a derivative of xd on entry and leaves as the derivative of uv (its rows times fu and fv).
inline void ApplyIntrinsics(const Eigen::Vector4d& intrinsics, const Eigen::Vector2d& xd,
                            Eigen::Vector2d* uv, Eigen::Matrix<double, 2, 3>* J) {
  const double fu = intrinsics[0];
  const double fv = intrinsics[1];
  *uv << fu * xd.x() + intrinsics[2], fv * xd.y() + intrinsics[3];
  if (J != nullptr) {
    J->row(0) *= fu;
    J->row(1) *= fv;
  }
}

// The inverse of ApplyIntrinsics: the normalised (distorted) coordinates of pixel uv.
inline Eigen::Vector2d RemoveIntrinsics(const Eigen::Vector4d& intrinsics,
                                        const Eigen::Vector2d& uv) {
  return Eigen::Vector2d((uv.x() - intrinsics[2]) / intrinsics[0],
                         (uv.y() - intrinsics[3]) / intrinsics[1]);
}

// Project of a model that distorts normalised coordinates (Camera::Distort(xn, &xd, &J_xd_xn)):
// z = 1 normalisation, distortion, intrinsics; J_uv_p, when not null, is chained through all
// three. xn and xd receive the normalised and the distorted coordinates (for the intrinsics
// Jacobian). False where NormalisePoint or Distort is.
template <typename Camera>
bool ProjectDistorted(const Camera& camera, const Eigen::Vector4d& intrinsics,
                      const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                      Eigen::Matrix<double, 2, 3>* J_uv_p, Eigen::Vector2d* xn,
                      Eigen::Vector2d* xd) {
  Eigen::Matrix<double, 2, 3> J_xn_p;
  if (!NormalisePoint(p_cam, xn, J_uv_p != nullptr ? &J_xn_p : nullptr)) return false;
  Eigen::Matrix2d J_xd_xn;
  if (!camera.Distort(*xn, xd, J_uv_p != nullptr ? &J_xd_xn : nullptr)) return false;
  if (J_uv_p != nullptr) *J_uv_p = J_xd_xn * J_xn_p;
  ApplyIntrinsics(intrinsics, *xd, uv, J_uv_p);
  return true;
}

// Unproject of such a model (Camera::Undistort(xd, &xn)): the ray through uv on z = 1.
template <typename Camera>
bool UnprojectDistorted(const Camera& camera, const Eigen::Vector4d& intrinsics,
                        const Eigen::Vector2d& uv, Eigen::Vector3d* p_cam_z1) {
  Eigen::Vector2d xn;
  if (!camera.Undistort(RemoveIntrinsics(intrinsics, uv), &xn)) return false;
  *p_cam_z1 << xn, 1.0;
  return true;
}

// The camera matrix [fu 0 cu; 0 fv cv; 0 0 1].
Eigen::Matrix3d CameraMatrix(const Eigen::Vector4d& intrinsics);

// The CameraParameters of a "pinhole" model; distortion null for distortion_model "none".
CameraParameters PinholeParameters(std::string distortion_model, const Eigen::Vector4d& intrinsics,
                                   const Eigen::Vector4d* distortion, int width, int height);

// Throws InvalidOptions unless fu, fv > 0, all four values finite and width, height > 0.
// `model` names the camera model in the message.
void CheckPinholeIntrinsics(std::string_view model, const Eigen::Vector4d& intrinsics, int width,
                            int height);

// Throws InvalidOptions naming `model` and the coefficient when one is not finite.
void CheckFiniteDistortion(std::string_view model, const Eigen::Vector4d& distortion);

}  // namespace mavis::internal
