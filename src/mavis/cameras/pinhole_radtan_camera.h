#pragma once

// PinholeRadtanCamera: Kalibr's "pinhole-radtan" (EuRoC "radial-tangential"), the OpenCV model
// with coefficients (k1, k2, p1, p2). On normalised coordinates (x, y) = (X/Z, Y/Z), r^2 = x^2+y^2:
//   xd = x (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2 x^2)
//   yd = y (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2 y^2) + 2 p2 x y
//   u = fu xd + cu,  v = fv yd + cv.
// The valid field is where the radial factor r (1 + k1 r^2 + k2 r^4) still grows with r: beyond
// its first maximum (barrel lenses) the polynomial folds back and maps points far outside the
// field of view into the image, so Project rejects them and Unproject never returns them.

#include <limits>
#include <string>

#include <Eigen/Core>

#include "mavis/cameras/camera_model.h"

namespace mavis {

class PinholeRadtanCamera final : public CameraModel {
 public:
  static constexpr int kNumIntrinsics = 8;  // fu fv cu cv k1 k2 p1 p2
  using IntrinsicsJacobian = Eigen::Matrix<double, 2, kNumIntrinsics>;

  // intrinsics = (fu, fv, cu, cv) in pixels, distortion = (k1, k2, p1, p2). Throws
  // InvalidOptions for a non-positive focal length or size, or a non-finite value.
  PinholeRadtanCamera(const Eigen::Vector4d& intrinsics, const Eigen::Vector4d& distortion,
                      int width, int height);

  std::string model_name() const override { return "pinhole-radtan"; }
  CameraParameters parameters() const override;
  int width() const override { return width_; }
  int height() const override { return height_; }

  bool Project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J_uv_p = nullptr) const override;
  // Newton iteration on the distortion; false when it does not converge or the solution lies
  // outside the valid field.
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* p_cam_z1) const override;

  // Project, plus d(uv)/d(fu, fv, cu, cv, k1, k2, p1, p2) when J_uv_intrinsics is not null.
  bool ProjectWithIntrinsicsJacobian(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                                     Eigen::Matrix<double, 2, 3>* J_uv_p,
                                     IntrinsicsJacobian* J_uv_intrinsics) const;

  // The distortion alone, on normalised coordinates: xn -> xd, J_xd_xn = d(xd)/d(xn). False
  // outside the valid field.
  bool Distort(const Eigen::Vector2d& xn, Eigen::Vector2d* xd,
               Eigen::Matrix2d* J_xd_xn = nullptr) const;
  // Inverse of Distort (Newton); false when it does not converge or leaves the valid field.
  bool Undistort(const Eigen::Vector2d& xd, Eigen::Vector2d* xn) const;

  const Eigen::Vector4d& intrinsics() const { return intrinsics_; }
  const Eigen::Vector4d& distortion() const { return distortion_; }
  Eigen::Matrix3d K() const;
  // Largest valid r^2 = (x^2 + y^2) of normalised coordinates; infinity when the radial
  // factor never folds back.
  double max_valid_r2() const { return max_r2_; }

 private:
  Eigen::Vector4d intrinsics_;
  Eigen::Vector4d distortion_;
  int width_ = 0;
  int height_ = 0;
  double max_r2_ = std::numeric_limits<double>::infinity();
};

}  // namespace mavis
