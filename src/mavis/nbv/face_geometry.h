#pragma once

// Per-face centroid, unit normal and area of a triangle mesh: what coverage and planning test
// views against. A degenerate face gets area 0 and a zero normal (no view ever sees it).

#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/triangle_mesh.h"

namespace mavis::nbv {

struct FaceGeometry {
  std::vector<Eigen::Vector3d> centroids;
  std::vector<Eigen::Vector3d> normals;  // unit, by the counter-clockwise winding
  std::vector<double> areas_m2;
  std::size_t size() const { return areas_m2.size(); }
};

FaceGeometry ComputeFaceGeometry(const TriangleMesh& mesh);

// Faces within `rings` vertex rings of a boundary edge (an edge used by one face only): the rim
// of the surface's holes and of its outer border. rings = 0 marks nothing.
std::vector<bool> MarkHoleBorderFaces(const TriangleMesh& mesh, int rings);

}  // namespace mavis::nbv
