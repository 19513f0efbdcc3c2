#pragma once

// SceneBuilder: assembles a Scene from textures, materials and placed meshes, the common path of
// the built-in generators (scene_generators.h) and the YAML description (scene_yaml.h).

#include <string>
#include <utility>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"
#include "mavis/sim/procedural_texture.h"
#include "mavis/sim/scene.h"

namespace mavis::sim {

class SceneBuilder {
 public:
  explicit SceneBuilder(std::string name);
  // Adds to an existing scene (e.g. markers onto a generated one).
  explicit SceneBuilder(Scene scene) : scene_(std::move(scene)) {}

  // Each returns the index of what it added.
  int AddTexture(Texture texture);
  int AddProceduralTexture(const std::string& name, const ProceduralTextureOptions& options);
  int AddMaterial(const std::string& name, int texture,
                  const Eigen::Vector3f& albedo = Eigen::Vector3f::Ones());
  // A procedural texture and a material of the same name using it.
  int AddTexturedMaterial(const std::string& name, const ProceduralTextureOptions& options,
                          const Eigen::Vector3f& albedo = Eigen::Vector3f::Ones());
  // Places `mesh` with T_world_mesh; `name` replaces the mesh's name.
  int AddMesh(const std::string& name, Mesh mesh, int material, const SE3d& T_world_mesh,
              bool moving = false);

  Lighting& lighting() { return scene_.lighting; }
  const Scene& scene() const { return scene_; }
  // Checks indices (materials, textures, triangles) and returns the scene.
  Scene Build() &&;

 private:
  Scene scene_;
};

// Throws std::logic_error (MAVIS_CHECK) when a mesh or material refers outside its arrays, or a
// mesh's normals/uvs do not match its vertices.
void CheckScene(const Scene& scene);

// A pose from a position and roll-pitch-yaw in radians (R = Rz(yaw) Ry(pitch) Rx(roll)).
SE3d PoseFromRpy(const Eigen::Vector3d& position, double roll, double pitch, double yaw);

}  // namespace mavis::sim
