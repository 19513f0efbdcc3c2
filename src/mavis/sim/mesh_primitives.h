#pragma once

// Mesh primitives for scene building: quads, boxes and cylinders in their own frame M, with
// per-vertex normals and texture coordinates whose scale is given in metres: a texture of
// extent texture_size_m (ProceduralTextureOptions::width_m()/height_m()) appears at its
// physical size, repeating beyond it. Triangles wind counter-clockwise seen from outside.

#include <Eigen/Core>

#include "mavis/sim/scene.h"

namespace mavis::sim {

// How a primitive's faces map onto a texture: one texture repeat covers texture_size_m, and
// offset_m shifts the pattern (so neighbouring objects with one texture look different).
struct UvMapping {
  Eigen::Vector2d texture_size_m = Eigen::Vector2d(1.0, 1.0);
  Eigen::Vector2d offset_m = Eigen::Vector2d::Zero();
};

// A rectangle in the x-y plane of M, centred on the origin, normal +z. Texture u runs along +x,
// v along -y (image rows down), so an image appears upright when +y is up.
Mesh MakeQuad(const Eigen::Vector2d& size_m, const UvMapping& uv = {});

// An axis-aligned box centred on the origin. `inward` flips the faces to look inside (rooms).
Mesh MakeBox(const Eigen::Vector3d& size_m, const UvMapping& uv = {}, bool inward = false);

// A cylinder along z of M, from z = -height/2 to +height/2, with caps; smooth side normals.
Mesh MakeCylinder(double radius_m, double height_m, int segments = 32, const UvMapping& uv = {});

// Moves the vertices of `mesh` by T_new_old (normals rotated); for merging parts into one mesh.
void TransformMesh(const SE3d& T_new_old, Mesh* mesh);

// Appends `part` (already in the frame of `into`) to `into`; normals and uvs must be present in
// both or in neither.
void AppendMesh(const Mesh& part, Mesh* into);

}  // namespace mavis::sim
