#pragma once

// Undistortion of points and images: from a camera's distorted pixels to an ideal pinhole
// (optionally rotated, for rectification). R_target_cam rotates camera-frame rays into the
// target frame (p_target = R_target_cam p_cam), the R of cv::undistortPoints and
// cv::initUndistortRectifyMap.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/geometry/so3.h"

namespace mavis {

struct UndistortedPoints {
  // Same order as the input; entries that are not valid are (0, 0).
  std::vector<Eigen::Vector2d> points;
  // 1 where the pixel could be unprojected and its ray lies in front of the target.
  std::vector<std::uint8_t> valid;
  int num_valid = 0;
};

// One pixel: false when the camera cannot unproject uv or its ray points behind the target.
bool UndistortPoint(const CameraModel& camera, const Eigen::Vector2d& uv,
                    const Eigen::Matrix3d& K_target, const SO3d& R_target_cam,
                    Eigen::Vector2d* uv_target);

// Distorted pixels of `camera` -> pixels K_target (x/z, y/z, 1) of the target frame. The
// identity K_target gives normalised coordinates, as cv::undistortPoints with an empty P.
UndistortedPoints UndistortPoints(const CameraModel& camera,
                                  const std::vector<Eigen::Vector2d>& uv_distorted,
                                  const Eigen::Matrix3d& K_target = Eigen::Matrix3d::Identity(),
                                  const SO3d& R_target_cam = SO3d());

// Maps for cv::remap(source_image, target_image, map_x, map_y, ...): target pixel (u, v) reads
// the source image at (map_x(v, u), map_y(v, u)).
struct UndistortionMaps {
  cv::Mat map_x;  // CV_32FC1, target size; -1 where the target ray has no valid source pixel
  cv::Mat map_y;  // CV_32FC1
  double valid_fraction = 0.0;  // share of target pixels whose ray projects into the source
};

// The maps that render `target` (an ideal pinhole in the target frame) from images of
// `camera`. Choose `target` with FitPinholeCamera (pinhole_fit.h) or build it by hand.
UndistortionMaps ComputeUndistortionMaps(const CameraModel& camera, const PinholeCamera& target,
                                         const SO3d& R_target_cam = SO3d());

}  // namespace mavis
