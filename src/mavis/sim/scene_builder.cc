#include "mavis/sim/scene_builder.h"

#include "mavis/base/errors.h"

namespace mavis::sim {

SceneBuilder::SceneBuilder(std::string name) { scene_.name = std::move(name); }

int SceneBuilder::AddTexture(Texture texture) {
  MAVIS_CHECK(!texture.image.empty(), "texture '{}' has no image", texture.name);
  scene_.textures.push_back(std::move(texture));
  return static_cast<int>(scene_.textures.size()) - 1;
}

int SceneBuilder::AddProceduralTexture(const std::string& name,
                                       const ProceduralTextureOptions& options) {
  return AddTexture(MakeProceduralTexture(name, options));
}

int SceneBuilder::AddMaterial(const std::string& name, int texture, const Eigen::Vector3f& albedo) {
  MAVIS_CHECK(texture >= -1 && texture < static_cast<int>(scene_.textures.size()));
  scene_.materials.push_back(Material{name, texture, albedo});
  return static_cast<int>(scene_.materials.size()) - 1;
}

int SceneBuilder::AddTexturedMaterial(const std::string& name,
                                      const ProceduralTextureOptions& options,
                                      const Eigen::Vector3f& albedo) {
  return AddMaterial(name, AddProceduralTexture(name, options), albedo);
}

int SceneBuilder::AddMesh(const std::string& name, Mesh mesh, int material,
                          const SE3d& T_world_mesh, bool moving) {
  MAVIS_CHECK(material >= 0 && material < static_cast<int>(scene_.materials.size()),
              "mesh '{}' uses material {} of {}", name, material, scene_.materials.size());
  mesh.name = name;
  mesh.material = material;
  mesh.T_world_mesh = T_world_mesh;
  mesh.moving = moving;
  scene_.meshes.push_back(std::move(mesh));
  return static_cast<int>(scene_.meshes.size()) - 1;
}

Scene SceneBuilder::Build() && {
  CheckScene(scene_);
  return std::move(scene_);
}

void CheckScene(const Scene& scene) {
  const int num_textures = static_cast<int>(scene.textures.size());
  for (const Material& m : scene.materials) {
    MAVIS_CHECK(m.texture >= -1 && m.texture < num_textures, "material '{}' uses texture {} of {}",
                m.name, m.texture, num_textures);
  }
  for (const Texture& t : scene.textures) {
    MAVIS_CHECK(!t.image.empty() && t.image.depth() == CV_8U &&
                    (t.image.channels() == 1 || t.image.channels() == 3),
                "texture '{}' must be a non-empty 8-bit grey or BGR image", t.name);
  }
  for (const Mesh& mesh : scene.meshes) {
    const size_t n = mesh.vertices.size();
    MAVIS_CHECK(mesh.material >= 0 && mesh.material < static_cast<int>(scene.materials.size()),
                "mesh '{}' uses material {} of {}", mesh.name, mesh.material,
                scene.materials.size());
    MAVIS_CHECK(mesh.normals.empty() || mesh.normals.size() == n,
                "mesh '{}': {} normals for {} "
                "vertices",
                mesh.name, mesh.normals.size(), n);
    MAVIS_CHECK(mesh.uvs.empty() || mesh.uvs.size() == n, "mesh '{}': {} uvs for {} vertices",
                mesh.name, mesh.uvs.size(), n);
    for (const Eigen::Vector3i& t : mesh.triangles) {
      MAVIS_CHECK(t.minCoeff() >= 0 && t.maxCoeff() < static_cast<int>(n),
                  "mesh '{}' has a triangle outside its {} vertices", mesh.name, n);
    }
  }
}

SE3d PoseFromRpy(const Eigen::Vector3d& position, double roll, double pitch, double yaw) {
  return SE3d(SO3d::RotZ(yaw) * SO3d::RotY(pitch) * SO3d::RotX(roll), position);
}

}  // namespace mavis::sim
