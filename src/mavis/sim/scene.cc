#include "mavis/sim/scene.h"

namespace mavis::sim {

Eigen::AlignedBox3d Scene::Bounds() const {
  Eigen::AlignedBox3d box;
  for (const Mesh& mesh : meshes) {
    for (const Eigen::Vector3f& v : mesh.vertices) box.extend(mesh.T_world_mesh * v.cast<double>());
  }
  return box;
}

int Scene::num_triangles() const {
  int n = 0;
  for (const Mesh& mesh : meshes) n += static_cast<int>(mesh.triangles.size());
  return n;
}

}  // namespace mavis::sim
