#pragma once

// Stereo rectification of two cameras from our models, like cv::stereoRectify (Bouguet): both
// cameras are turned by half their relative rotation and then together until the baseline
// lies on the x axis, so that a point's rectified images share the row v. Frames: T_cam0_cam1
// maps cam1 coordinates into cam0 (p_cam0 = T_cam0_cam1 p_cam1); the rectified frames rect0
// and rect1 are parallel, rect1 sits at (baseline_m, 0, 0) in rect0.

#include "mavis/cameras/camera_model.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/cameras/pinhole_fit.h"
#include "mavis/cameras/undistortion.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/so3.h"

namespace mavis {

struct StereoRectification {
  SO3d R_rect0_cam0;     // p_rect0 = R_rect0_cam0 p_cam0 (cv::stereoRectify's R1)
  SO3d R_rect1_cam1;     // p_rect1 = R_rect1_cam1 p_cam1 (R2)
  PinholeCamera camera;  // the common ideal camera of both rectified images (P1 = P2 up to Tx)
  // x of the rect1 origin in rect0, metres: positive when cam1 sits to the right of cam0.
  // Disparity u0 - u1 = fu * baseline_m / z_rect0.
  double baseline_m = 0.0;

  // Depth z_rect0 (metres) of a rectified match with disparity u0 - u1 (pixels).
  double DepthFromDisparity(double disparity_px) const;
};

// The rig must be roughly horizontal: the baseline turns onto the x axis by the shortest
// rotation, so a vertical rig would give images turned by 90 degrees. options choose the size
// and field of the common camera (width/height 0: cam0's) over the field both cameras see
// (balance 0) or either sees (balance 1). Throws InvalidOptions for coincident camera centres.
StereoRectification ComputeStereoRectification(const CameraModel& cam0, const CameraModel& cam1,
                                               const SE3d& T_cam0_cam1,
                                               const PinholeFitOptions& options = {});

struct StereoRectificationMaps {
  UndistortionMaps cam0;
  UndistortionMaps cam1;
};

StereoRectificationMaps ComputeStereoRectificationMaps(const CameraModel& cam0,
                                                       const CameraModel& cam1,
                                                       const StereoRectification& rectification);

}  // namespace mavis
