#pragma once

// CreateCamera: the one place that turns calibration-file parameters into a CameraModel.
//
// Accepted spellings (compared case-insensitively), Kalibr and EuRoC:
//   camera_model "pinhole" with distortion_model
//     "radtan" | "radial-tangential" | "plumb_bob"     -> PinholeRadtanCamera (k1 k2 p1 p2)
//     "equidistant" | "equi" | "fisheye" | "kannala-brandt" -> PinholeEquiCamera (k1 k2 k3 k4)
//     "none" | "" -> PinholeCamera (distortion empty or all zero)
//   camera_model "pinhole-radtan" / "pinhole-equi" (or "pinhole-equidistant"): the distortion is
//     in the name; distortion_model may then be empty, name the same distortion, or keep the
//     CameraParameters default "radtan", which the name overrides.
// intrinsics are fu fv cu cv (4 values). Errors throw InvalidOptions with a message that stands
// alone ("unknown camera model 'omni'; known: pinhole-radtan, pinhole-equi, pinhole"); file
// readers prefix it with file:line in an InputError.

#include <memory>

#include "mavis/cameras/camera_model.h"

namespace mavis {

std::shared_ptr<const CameraModel> CreateCamera(const CameraParameters& parameters);

}  // namespace mavis
