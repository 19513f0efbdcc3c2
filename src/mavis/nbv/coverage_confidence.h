#pragma once

// MVS confidence per face from the fused point cloud the surface was meshed from. Poisson
// reconstruction closes gaps between measured points with a smooth extrapolation; a face far
// from every fused point was never measured, however well the cameras saw the place it
// occupies. Confidence is 1 for a face with a fused point within support_radius_m of its
// centroid and falls linearly to 0 at twice that distance.

#include <vector>

#include "mavis/geometry/point_cloud.h"
#include "mavis/geometry/triangle_mesh.h"

namespace mavis::nbv {

// One value in [0, 1] per face of `mesh`. support_radius_m must be > 0 (InvalidOptions).
std::vector<double> FaceSupportConfidence(const TriangleMesh& mesh, const PointCloud& fused,
                                          double support_radius_m);

}  // namespace mavis::nbv
