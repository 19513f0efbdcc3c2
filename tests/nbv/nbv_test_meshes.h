#pragma once

// Small meshes and cameras with known visibility, shared by the nbv tests.

#include <Eigen/Core>

#include "mavis/geometry/triangle_mesh.h"
#include "mavis/nbv/camera_view.h"

namespace mavis::nbv::testing {

// An n x n grid of squares (2 n^2 faces) of side `size_m` centred on `center`, in the plane
// spanned by `u` and `v`; faces wind counter-clockwise seen from u x v.
inline void AppendGrid(int n, double size_m, const Eigen::Vector3d& center,
                       const Eigen::Vector3d& u, const Eigen::Vector3d& v, TriangleMesh* mesh) {
  const int base = static_cast<int>(mesh->vertices.size());
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const double a = (static_cast<double>(i) / n - 0.5) * size_m;
      const double b = (static_cast<double>(j) / n - 0.5) * size_m;
      mesh->vertices.push_back(center + a * u + b * v);
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int p = base + j * (n + 1) + i;
      mesh->triangles.emplace_back(p, p + 1, p + n + 2);
      mesh->triangles.emplace_back(p, p + n + 2, p + n + 1);
    }
  }
}

// A horizontal grid at height z, normals up.
inline TriangleMesh FloorGrid(int n, double size_m, double z = 0.0) {
  TriangleMesh mesh;
  AppendGrid(n, size_m, Eigen::Vector3d(0, 0, z), Eigen::Vector3d::UnitX(),
             Eigen::Vector3d::UnitY(), &mesh);
  return mesh;
}

// 640 x 480, 90 degrees horizontal field of view, at T_world_cam.
inline CameraView TestCamera(const SE3d& T_world_cam) {
  return CameraView{.fx = 320.0,
                    .fy = 320.0,
                    .cx = 319.5,
                    .cy = 239.5,
                    .width = 640,
                    .height = 480,
                    .T_world_cam = T_world_cam};
}

}  // namespace mavis::nbv::testing
