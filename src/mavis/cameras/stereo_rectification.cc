#include "mavis/cameras/stereo_rectification.h"

#include <cmath>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis {

double StereoRectification::DepthFromDisparity(double disparity_px) const {
  return camera.intrinsics()[0] * baseline_m / disparity_px;
}

StereoRectification ComputeStereoRectification(const CameraModel& cam0, const CameraModel& cam1,
                                               const SE3d& T_cam0_cam1,
                                               const PinholeFitOptions& options) {
  options.Check();
  const Eigen::Vector3d t_cam0_cam1 = T_cam0_cam1.translation();
  const double baseline = t_cam0_cam1.norm();
  if (!(baseline > 1e-9)) {
    throw InvalidOptions(fmt::format(
        "stereo rectification needs distinct camera centres, baseline is {} m", baseline));
  }
  // Middle frame M: cam0 turned forward by half of R_cam0_cam1, cam1 back by the other half,
  // which spreads the loss of field evenly over both images.
  const SO3d R_m_cam0 = SO3d::Exp(-0.5 * T_cam0_cam1.rotation().Log());
  const SO3d R_m_cam1 = R_m_cam0 * T_cam0_cam1.rotation();
  // Turn the baseline (cam1's centre seen from M) onto +x or -x, whichever is closer.
  const Eigen::Vector3d b_m = (R_m_cam0 * t_cam0_cam1) / baseline;
  const Eigen::Vector3d target(b_m.x() >= 0.0 ? 1.0 : -1.0, 0.0, 0.0);
  const Eigen::Vector3d axis = b_m.cross(target);
  const double angle = std::atan2(axis.norm(), b_m.dot(target));
  const SO3d R_rect_m = axis.norm() > 1e-15 ? SO3d::Exp(axis.normalized() * angle) : SO3d();
  const SO3d R_rect0_cam0 = R_rect_m * R_m_cam0;
  const SO3d R_rect1_cam1 = R_rect_m * R_m_cam1;

  PinholeFitOptions sized = options;
  if (sized.width == 0) sized.width = cam0.width();
  if (sized.height == 0) sized.height = cam0.height();
  const CameraField field =
      CombineFields(ComputeCameraField(cam0, R_rect0_cam0, options.max_field_angle_deg),
                    ComputeCameraField(cam1, R_rect1_cam1, options.max_field_angle_deg));
  return StereoRectification{
      .R_rect0_cam0 = R_rect0_cam0,
      .R_rect1_cam1 = R_rect1_cam1,
      .camera = FitPinholeToField(field, sized),
      .baseline_m = (R_rect0_cam0 * t_cam0_cam1).x(),
  };
}

StereoRectificationMaps ComputeStereoRectificationMaps(const CameraModel& cam0,
                                                       const CameraModel& cam1,
                                                       const StereoRectification& rectification) {
  return {ComputeUndistortionMaps(cam0, rectification.camera, rectification.R_rect0_cam0),
          ComputeUndistortionMaps(cam1, rectification.camera, rectification.R_rect1_cam1)};
}

}  // namespace mavis
