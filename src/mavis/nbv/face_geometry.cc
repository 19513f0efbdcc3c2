#include "mavis/nbv/face_geometry.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

#include <Eigen/Geometry>

namespace mavis::nbv {

FaceGeometry ComputeFaceGeometry(const TriangleMesh& mesh) {
  FaceGeometry g;
  const std::size_t n = mesh.triangles.size();
  g.centroids.resize(n);
  g.normals.resize(n);
  g.areas_m2.resize(n);
  for (std::size_t f = 0; f < n; ++f) {
    const Eigen::Vector3i& t = mesh.triangles[f];
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double norm = cross.norm();
    g.centroids[f] = (a + b + c) / 3.0;
    g.areas_m2[f] = 0.5 * norm;
    g.normals[f] = norm > 1e-15 ? Eigen::Vector3d(cross / norm) : Eigen::Vector3d::Zero();
  }
  return g;
}

std::vector<bool> MarkHoleBorderFaces(const TriangleMesh& mesh, int rings) {
  const std::size_t num_faces = mesh.triangles.size();
  std::vector<bool> marked(num_faces, false);
  if (rings <= 0 || num_faces == 0) return marked;
  // Undirected edge -> number of faces using it.
  std::unordered_map<std::uint64_t, int> edge_uses;
  edge_uses.reserve(3 * num_faces);
  auto key = [](int a, int b) {
    const auto lo = static_cast<std::uint64_t>(std::min(a, b));
    const auto hi = static_cast<std::uint64_t>(std::max(a, b));
    return (hi << 32) | lo;
  };
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++edge_uses[key(t[k], t[(k + 1) % 3])];
  }
  std::vector<bool> vertex_marked(mesh.vertices.size(), false);
  for (const auto& [edge, uses] : edge_uses) {
    if (uses != 1) continue;
    vertex_marked[edge & 0xFFFFFFFFu] = true;
    vertex_marked[edge >> 32] = true;
  }
  // Each ring: faces touching a marked vertex are marked, then their vertices join.
  for (int ring = 0; ring < rings; ++ring) {
    std::vector<bool> next = vertex_marked;
    for (std::size_t f = 0; f < num_faces; ++f) {
      const Eigen::Vector3i& t = mesh.triangles[f];
      if (!(vertex_marked[t[0]] || vertex_marked[t[1]] || vertex_marked[t[2]])) continue;
      marked[f] = true;
      for (int k = 0; k < 3; ++k) next[t[k]] = true;
    }
    vertex_marked.swap(next);
  }
  return marked;
}

}  // namespace mavis::nbv
