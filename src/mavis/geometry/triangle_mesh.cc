#include "mavis/geometry/triangle_mesh.h"

namespace mavis {

bool TriangleMesh::IsConsistent() const {
  const auto n = static_cast<int>(vertices.size());
  if (!normals.empty() && normals.size() != vertices.size()) return false;
  if (!colors.empty() && colors.size() != vertices.size()) return false;
  for (const Eigen::Vector3i& t : triangles) {
    if ((t.array() < 0).any() || (t.array() >= n).any()) return false;
  }
  return true;
}

}  // namespace mavis
