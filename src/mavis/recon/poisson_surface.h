#pragma once

// Screened Poisson surface reconstruction of an oriented point cloud (Open3D's implementation of
// Kazhdan and Hoppe), trimmed where the octree density is low, which removes the closed-surface
// extrapolation Poisson adds away from the data.

#include "mavis/geometry/point_cloud.h"
#include "mavis/geometry/triangle_mesh.h"

namespace mavis::recon {

struct PoissonOptions {
  int depth = 9;                   // octree depth
  double density_quantile = 0.05;  // vertices below this density quantile are removed
  double max_distance_m = 0.0;     // > 0: also remove vertices farther from every point
  int num_threads = 1;
  void Check() const;
};

// cloud needs normals. Returns an empty mesh for fewer than 10 points.
TriangleMesh PoissonSurface(const PointCloud& cloud, const PoissonOptions& options);

}  // namespace mavis::recon
