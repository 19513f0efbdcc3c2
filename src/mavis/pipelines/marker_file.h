#pragma once

// The fiducial markers of a site: AprilTag (tag36h11) ids, sizes and world poses, for
// `mavis coslam --markers FILE` (coslam/marker_frame.h). YAML:
//
//   markers:
//     - {id: 20, size_m: 0.4, position_world: [-1.6, -5.995, 0.9], facing_world: [0, 1, 0]}
//     - {id: 21, size_m: 0.4, position_world: [1.0, -5.995, 1.2], rotation_rpy_deg: [90, 0, 180]}
//
// size_m is the black square's edge; the marker frame is that of features/april_tag.h (x right,
// y up on the upright marker, z out of its face). The orientation is either facing_world (an
// upright marker facing that horizontal direction, e.g. a wall's inward normal) or
// rotation_rpy_deg (of T_world_marker, R = Rz(yaw) Ry(pitch) Rx(roll)). Errors are InputErrors
// naming the file and line.

#include <filesystem>
#include <string>
#include <vector>

#include "mavis/coslam/marker_frame.h"

namespace mavis::pipelines {

// `mavis sim` writes one (markers.yaml at the dataset's root) for a scene with markers.
std::vector<coslam::KnownMarker> LoadMarkerFile(const std::filesystem::path& path);

}  // namespace mavis::pipelines
