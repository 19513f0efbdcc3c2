#pragma once

// Pieces shared by the pinhole-based camera models: the z = 1 normalisation with its Jacobian
// and the checks every constructor runs on its parameters.

#include <string_view>

#include <Eigen/Core>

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

// Throws InvalidOptions unless fu, fv > 0, all four values finite and width, height > 0.
// `model` names the camera model in the message.
void CheckPinholeIntrinsics(std::string_view model, const Eigen::Vector4d& intrinsics, int width,
                            int height);

// Throws InvalidOptions naming `model` and the coefficient when one is not finite.
void CheckFiniteDistortion(std::string_view model, const Eigen::Vector4d& distortion);

}  // namespace mavis::internal
