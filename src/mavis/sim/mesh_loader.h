#pragma once

// Mesh files (OBJ, PLY, glTF/GLB, and the other formats assimp reads) loaded as scene meshes:
// one Mesh per mesh of the file, node transforms applied, in the file's units times `scale`.
// Materials and textures of the file are not used: the caller assigns a scene material.

#include <filesystem>
#include <vector>

#include "mavis/sim/scene.h"

namespace mavis::sim {

struct MeshLoadOptions {
  double scale = 1.0;           // file units to metres
  bool smooth_normals = false;  // generate smooth normals where the file has none (else flat)

  void Check() const;
};

// Throws InputError naming the file when it cannot be read or holds no triangles.
std::vector<Mesh> LoadMeshFile(const std::filesystem::path& path,
                               const MeshLoadOptions& options = {});

}  // namespace mavis::sim
