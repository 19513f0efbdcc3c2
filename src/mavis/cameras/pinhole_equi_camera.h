#pragma once

// PinholeEquiCamera: Kalibr's "pinhole-equi" ("equidistant"), the Kannala-Brandt model of
// OpenCV's cv::fisheye with coefficients (k1, k2, k3, k4). On normalised coordinates
// (x, y) = (X/Z, Y/Z), r = |(x, y)|, theta = atan(r) (the angle to the optical axis):
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//   (xd, yd) = theta_d / r (x, y),  u = fu xd + cu,  v = fv yd + cv.
// The valid field is theta < max_valid_theta(): below pi/2 (CameraModel works with points in
// front of the camera) and below the first maximum of theta_d(theta), where the lens model
// would fold back.

#include <string>

#include <Eigen/Core>

#include "mavis/cameras/camera_model.h"

namespace mavis {

class PinholeEquiCamera final : public CameraModel {
 public:
  static constexpr int kNumIntrinsics = 8;  // fu fv cu cv k1 k2 k3 k4
  using IntrinsicsJacobian = Eigen::Matrix<double, 2, kNumIntrinsics>;

  // intrinsics = (fu, fv, cu, cv) in pixels, distortion = (k1, k2, k3, k4). Throws
  // InvalidOptions for a non-positive focal length or size, or a non-finite value.
  PinholeEquiCamera(const Eigen::Vector4d& intrinsics, const Eigen::Vector4d& distortion, int width,
                    int height);

  std::string model_name() const override { return "pinhole-equi"; }
  CameraParameters parameters() const override;
  int width() const override { return width_; }
  int height() const override { return height_; }

  bool Project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J_uv_p = nullptr) const override;
  // Newton iteration on theta_d(theta); false when it does not converge or the ray is at or
  // beyond max_valid_theta() (which includes every ray at 90 degrees or more).
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* p_cam_z1) const override;

  // Project, plus d(uv)/d(fu, fv, cu, cv, k1, k2, k3, k4) when J_uv_intrinsics is not null.
  bool ProjectWithIntrinsicsJacobian(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                                     Eigen::Matrix<double, 2, 3>* J_uv_p,
                                     IntrinsicsJacobian* J_uv_intrinsics) const;

  // The distortion alone, on normalised coordinates: xn -> xd, J_xd_xn = d(xd)/d(xn). False
  // outside the valid field.
  bool Distort(const Eigen::Vector2d& xn, Eigen::Vector2d* xd,
               Eigen::Matrix2d* J_xd_xn = nullptr) const;
  // Inverse of Distort; false when it does not converge or leaves the valid field.
  bool Undistort(const Eigen::Vector2d& xd, Eigen::Vector2d* xn) const;

  const Eigen::Vector4d& intrinsics() const { return intrinsics_; }
  const Eigen::Vector4d& distortion() const { return distortion_; }
  Eigen::Matrix3d K() const;
  // Largest valid angle to the optical axis, rad (< pi/2).
  double max_valid_theta() const { return max_theta_; }

 private:
  // theta_d(theta) and d(theta_d)/d(theta).
  double ThetaD(double theta) const;
  double ThetaDDerivative(double theta) const;

  Eigen::Vector4d intrinsics_;
  Eigen::Vector4d distortion_;
  int width_ = 0;
  int height_ = 0;
  double max_theta_ = 0.0;
};

}  // namespace mavis
