#pragma once

// Choosing the ideal pinhole camera that undistortion or rectification maps a camera onto:
// CameraField measures which rays a camera sees (as rectangles on the z = 1 plane of a target
// frame), FitPinholeCamera places a pinhole of a given size over that field, from "every target
// pixel valid" (balance 0, crops) to "every source pixel kept" (balance 1, black borders), as
// cv::fisheye::estimateNewCameraMatrixForUndistortRectify does.

#include "mavis/cameras/camera_model.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/geometry/so3.h"

namespace mavis {

// Axis-aligned rectangle on the z = 1 plane of a frame: normalised coordinates x/z, y/z.
struct NormalisedRect {
  double x_min = 0.0;
  double x_max = 0.0;
  double y_min = 0.0;
  double y_max = 0.0;

  double width() const { return x_max - x_min; }
  double height() const { return y_max - y_min; }
  bool empty() const { return !(x_max > x_min && y_max > y_min); }
};

// The field of view of a camera seen from a target frame T (p_T = R_target_cam p_cam), within
// max_field_angle_deg of T's optical axis.
struct CameraField {
  // Every ray through this rectangle hits a valid pixel (centre range [0, w-1] x [0, h-1]).
  NormalisedRect inner;
  // Holds the ray of every valid pixel of the camera.
  NormalisedRect outer;
};

struct PinholeFitOptions {
  int width = 0;  // target image size, pixels; 0: the source camera's
  int height = 0;
  // 0: every target pixel sees the source image (crop); 1: every valid source pixel lands in
  // the target image; values between blend the field sizes and centres linearly.
  double balance = 0.0;
  double fov_scale = 1.0;               // > 1 widens the chosen field (divides the focal length)
  bool same_focal = true;               // fu = fv (square pixels)
  bool centre_principal_point = false;  // (cu, cv) at the image centre, field symmetric
  double max_field_angle_deg = 75.0;    // rays further from the target axis count as unseen

  void Check() const;
};

// Samples the camera's image border (every pixel), pulls samples that cannot be unprojected (or
// that point more than max_field_angle_deg away from T's axis) towards the image centre until
// they can, and returns the rectangles. Throws InvalidOptions when no border sample is usable.
CameraField ComputeCameraField(const CameraModel& camera, const SO3d& R_target_cam = SO3d(),
                               double max_field_angle_deg = 75.0);

// Field seen by both cameras (inner: intersection) and by either (outer: union).
CameraField CombineFields(const CameraField& a, const CameraField& b);

// The pinhole camera of the given size over `field` (options.width/height must be > 0 here).
PinholeCamera FitPinholeToField(const CameraField& field, const PinholeFitOptions& options);

// FitPinholeToField(ComputeCameraField(camera, R_target_cam), options), with width and height
// defaulting to the camera's.
PinholeCamera FitPinholeCamera(const CameraModel& camera, const PinholeFitOptions& options = {},
                               const SO3d& R_target_cam = SO3d());

}  // namespace mavis
