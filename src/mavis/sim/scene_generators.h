#pragma once

// The built-in scenes, each a pure function of its options (same seed, same scene):
//   room       a 10 x 8 x 3 m indoor room: wood/tile/carpet floor, textured ceiling, brick,
//              plaster and plain walls with posters, tables, chairs, shelves with books,
//              cabinets and a bin. World origin at the floor centre, z up.
//   floor      a 24 x 24 m floor of nine differently textured 8 m patches for a downward
//              camera, with steps, boxes and low-texture (plain) patches.
//   arena      a 16 x 12 x 4 m indoor arena with walls, box and pillar obstacles, and one
//              textured cylinder named "target" marked moving (radius 0.3 m, height 1.2 m,
//              centred 0.6 m above the floor at the origin until the world moves it).
//   structure  outdoors: a house (8 x 6 x 3 m walls, gabled roof with overhangs, chimney) and a
//              gate-like frame on textured ground. Meshes of the structure are named
//              "structure/..."; StructureGroundTruth() returns them as one world mesh.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mavis/sim/scene.h"

namespace mavis::sim {

struct SceneGeneratorOptions {
  std::uint64_t seed = 1;
  // Multiplies every texture's texel density (and so its bake size); < 1 builds faster scenes
  // for tests, > 1 sharper ones for close views.
  double texel_scale = 1.0;

  void Check() const;  // texel_scale in (0, 4]
};

Scene MakeRoomScene(const SceneGeneratorOptions& options = {});
Scene MakeFloorScene(const SceneGeneratorOptions& options = {});
Scene MakeArenaScene(const SceneGeneratorOptions& options = {});
Scene MakeStructureScene(const SceneGeneratorOptions& options = {});

// "room", "floor", "arena", "structure".
std::vector<std::string> BuiltinSceneNames();
// Throws InvalidOptions naming the known scenes for an unknown name.
Scene MakeBuiltinScene(std::string_view name, const SceneGeneratorOptions& options = {});

// Triangles in world coordinates (metres), the form mesh writers (PLY) and the reconstruction
// evaluation take.
struct WorldMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

// The meshes whose names start with `name_prefix`, at their current poses, merged.
WorldMesh ExtractWorldMesh(const Scene& scene, std::string_view name_prefix);
// The ground-truth surface of the `structure` scene (its "structure/" meshes).
WorldMesh StructureGroundTruth(const Scene& scene);

}  // namespace mavis::sim
