#pragma once

// Fiducial markers in simulated scenes: an AprilTag (tag36h11) plate, the marker with two bits
// of white border on a quad, placed by the marker frame of features/april_tag.h (x right, y up
// on the upright marker, z out of its face). The caller keeps the plate a few millimetres in
// front of the surface it hangs on, so that depth tests do not mix the two.

#include <string>

#include "mavis/geometry/se3.h"
#include "mavis/sim/scene_builder.h"

namespace mavis::sim {

struct MarkerPlacement {
  int id = 0;
  double size_m = 0.4;  // edge of the black square (features/april_tag.h)
  SE3d T_world_marker;
};

// Adds texture, material and mesh "marker<id>"; returns the mesh index.
int AddAprilTagPlate(SceneBuilder* builder, const MarkerPlacement& marker);

}  // namespace mavis::sim
