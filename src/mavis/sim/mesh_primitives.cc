#include "mavis/sim/mesh_primitives.h"

#include <cmath>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::sim {
namespace {

// Adds a planar face with corners origin, origin + a, origin + a + b, origin + b; its normal is
// a x b (normalised). The face's own 2D coordinates (along a and b, metres) give the uvs.
void AddFace(const Eigen::Vector3d& origin, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
             const UvMapping& uv, Mesh* mesh) {
  const int base = static_cast<int>(mesh->vertices.size());
  const Eigen::Vector3f n = a.cross(b).normalized().cast<float>();
  const double la = a.norm();
  const double lb = b.norm();
  const Eigen::Vector2d corners[4] = {{0, 0}, {la, 0}, {la, lb}, {0, lb}};
  for (const Eigen::Vector2d& c : corners) {
    const Eigen::Vector3d p = origin + a * (c.x() / la) + b * (c.y() / lb);
    mesh->vertices.push_back(p.cast<float>());
    mesh->normals.push_back(n);
    // v runs against b so that with b pointing up the image stands upright.
    const Eigen::Vector2d t((c.x() + uv.offset_m.x()) / uv.texture_size_m.x(),
                            (lb - c.y() + uv.offset_m.y()) / uv.texture_size_m.y());
    mesh->uvs.push_back(t.cast<float>());
  }
  mesh->triangles.emplace_back(base, base + 1, base + 2);
  mesh->triangles.emplace_back(base, base + 2, base + 3);
}

void CheckUv(const UvMapping& uv) {
  MAVIS_CHECK(uv.texture_size_m.x() > 0 && uv.texture_size_m.y() > 0,
              "texture_size_m must be positive, got {} {}", uv.texture_size_m.x(),
              uv.texture_size_m.y());
}

}  // namespace

Mesh MakeQuad(const Eigen::Vector2d& size_m, const UvMapping& uv) {
  MAVIS_CHECK(size_m.x() > 0 && size_m.y() > 0);
  CheckUv(uv);
  Mesh mesh;
  mesh.name = "quad";
  AddFace(Eigen::Vector3d(-size_m.x() / 2, -size_m.y() / 2, 0), Eigen::Vector3d(size_m.x(), 0, 0),
          Eigen::Vector3d(0, size_m.y(), 0), uv, &mesh);
  return mesh;
}

Mesh MakeBox(const Eigen::Vector3d& size_m, const UvMapping& uv, bool inward) {
  MAVIS_CHECK(size_m.minCoeff() > 0);
  CheckUv(uv);
  Mesh mesh;
  mesh.name = "box";
  const Eigen::Vector3d h = size_m / 2;
  const double x = size_m.x();
  const double y = size_m.y();
  const double z = size_m.z();
  // Each face: origin at its lower-left corner seen from outside, a to the right, b up.
  AddFace({-h.x(), -h.y(), -h.z()}, {x, 0, 0}, {0, 0, z}, uv, &mesh);  // -y
  AddFace({h.x(), -h.y(), -h.z()}, {0, y, 0}, {0, 0, z}, uv, &mesh);   // +x
  AddFace({h.x(), h.y(), -h.z()}, {-x, 0, 0}, {0, 0, z}, uv, &mesh);   // +y
  AddFace({-h.x(), h.y(), -h.z()}, {0, -y, 0}, {0, 0, z}, uv, &mesh);  // -x
  AddFace({-h.x(), -h.y(), h.z()}, {x, 0, 0}, {0, y, 0}, uv, &mesh);   // +z
  AddFace({-h.x(), h.y(), -h.z()}, {x, 0, 0}, {0, -y, 0}, uv, &mesh);  // -z
  if (inward) {
    for (Eigen::Vector3f& n : mesh.normals) n = -n;
    for (Eigen::Vector3i& t : mesh.triangles) std::swap(t.y(), t.z());
  }
  return mesh;
}

Mesh MakeCylinder(double radius_m, double height_m, int segments, const UvMapping& uv) {
  MAVIS_CHECK(radius_m > 0 && height_m > 0 && segments >= 3);
  CheckUv(uv);
  Mesh mesh;
  mesh.name = "cylinder";
  const double circumference = 2.0 * std::numbers::pi * radius_m;
  const float hz = static_cast<float>(height_m / 2);
  // Side: a seam column is duplicated so that u runs continuously around.
  for (int i = 0; i <= segments; ++i) {
    const double a = 2.0 * std::numbers::pi * i / segments;
    const Eigen::Vector3f n(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0);
    const float u = static_cast<float>((circumference * i / segments + uv.offset_m.x()) /
                                       uv.texture_size_m.x());
    for (int k = 0; k < 2; ++k) {
      const float z = k == 0 ? -hz : hz;
      mesh.vertices.emplace_back(static_cast<float>(radius_m) * n.x(),
                                 static_cast<float>(radius_m) * n.y(), z);
      mesh.normals.push_back(n);
      mesh.uvs.emplace_back(u,
                            static_cast<float>((hz - z + uv.offset_m.y()) / uv.texture_size_m.y()));
    }
  }
  for (int i = 0; i < segments; ++i) {
    const int b = 2 * i;
    mesh.triangles.emplace_back(b, b + 2, b + 3);
    mesh.triangles.emplace_back(b, b + 3, b + 1);
  }
  // Caps: fans around a centre vertex, uvs from the cap's x-y coordinates.
  for (int k = 0; k < 2; ++k) {
    const float z = k == 0 ? -hz : hz;
    const Eigen::Vector3f n(0, 0, k == 0 ? -1.0f : 1.0f);
    const int centre = static_cast<int>(mesh.vertices.size());
    const auto cap_uv = [&](double px, double py) {
      return Eigen::Vector2f(
          static_cast<float>((px + radius_m + uv.offset_m.x()) / uv.texture_size_m.x()),
          static_cast<float>((radius_m - py + uv.offset_m.y()) / uv.texture_size_m.y()));
    };
    mesh.vertices.emplace_back(0, 0, z);
    mesh.normals.push_back(n);
    mesh.uvs.push_back(cap_uv(0, 0));
    for (int i = 0; i < segments; ++i) {
      const double a = 2.0 * std::numbers::pi * i / segments;
      const double px = radius_m * std::cos(a);
      const double py = radius_m * std::sin(a);
      mesh.vertices.emplace_back(static_cast<float>(px), static_cast<float>(py), z);
      mesh.normals.push_back(n);
      mesh.uvs.push_back(cap_uv(px, py));
    }
    for (int i = 0; i < segments; ++i) {
      const int a = centre + 1 + i;
      const int b = centre + 1 + (i + 1) % segments;
      if (k == 0) {
        mesh.triangles.emplace_back(centre, b, a);
      } else {
        mesh.triangles.emplace_back(centre, a, b);
      }
    }
  }
  return mesh;
}

void TransformMesh(const SE3d& T_new_old, Mesh* mesh) {
  const Eigen::Matrix3f R = T_new_old.rotation().matrix().cast<float>();
  const Eigen::Vector3f t = T_new_old.translation().cast<float>();
  for (Eigen::Vector3f& v : mesh->vertices) v = R * v + t;
  for (Eigen::Vector3f& n : mesh->normals) n = R * n;
}

void AppendMesh(const Mesh& part, Mesh* into) {
  MAVIS_CHECK(part.normals.empty() == into->normals.empty() || into->vertices.empty());
  MAVIS_CHECK(part.uvs.empty() == into->uvs.empty() || into->vertices.empty());
  const int base = static_cast<int>(into->vertices.size());
  into->vertices.insert(into->vertices.end(), part.vertices.begin(), part.vertices.end());
  into->normals.insert(into->normals.end(), part.normals.begin(), part.normals.end());
  into->uvs.insert(into->uvs.end(), part.uvs.begin(), part.uvs.end());
  for (const Eigen::Vector3i& t : part.triangles) {
    into->triangles.push_back(t + Eigen::Vector3i::Constant(base));
  }
}

}  // namespace mavis::sim
