#pragma once

// PinholeCamera: the ideal pinhole ("pinhole", no distortion), u = fu x/z + cu, v = fv y/z + cv.
// It is also the target of undistortion and stereo rectification (undistortion.h,
// stereo_rectification.h). Pixels and frames as in camera_model.h.

#include <string>

#include <Eigen/Core>

#include "mavis/cameras/camera_model.h"

namespace mavis {

class PinholeCamera final : public CameraModel {
 public:
  static constexpr int kNumIntrinsics = 4;  // fu fv cu cv
  using IntrinsicsJacobian = Eigen::Matrix<double, 2, kNumIntrinsics>;

  // intrinsics = (fu, fv, cu, cv) in pixels. Throws InvalidOptions for a non-positive focal
  // length or size, or a non-finite value.
  PinholeCamera(const Eigen::Vector4d& intrinsics, int width, int height);
  // From a camera matrix [fu 0 cu; 0 fv cv; 0 0 1] (its skew must be zero).
  static PinholeCamera FromK(const Eigen::Matrix3d& K, int width, int height);

  std::string model_name() const override { return "pinhole"; }
  CameraParameters parameters() const override;
  int width() const override { return width_; }
  int height() const override { return height_; }

  bool Project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J_uv_p = nullptr) const override;
  // Every pixel has a ray: always true.
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* p_cam_z1) const override;

  // Project, plus d(uv)/d(fu, fv, cu, cv) when J_uv_intrinsics is not null.
  bool ProjectWithIntrinsicsJacobian(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                                     Eigen::Matrix<double, 2, 3>* J_uv_p,
                                     IntrinsicsJacobian* J_uv_intrinsics) const;

  const Eigen::Vector4d& intrinsics() const { return intrinsics_; }
  Eigen::Matrix3d K() const;

 private:
  Eigen::Vector4d intrinsics_;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace mavis
