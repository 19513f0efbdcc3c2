#pragma once

// TriangleMesh: an indexed triangle mesh (a PLY `vertex` + `face` pair). Vertices in metres;
// triangles list three vertex indices, counter-clockwise seen from the side the normal points to.

#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/point_cloud.h"

namespace mavis {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // indices into vertices
  std::vector<Eigen::Vector3d> normals;    // per vertex: empty or one per vertex
  std::vector<Rgb8> colors;                // per vertex: empty or one per vertex

  // True when the optional arrays fit the vertices and every index is in range.
  bool IsConsistent() const;
};

}  // namespace mavis
