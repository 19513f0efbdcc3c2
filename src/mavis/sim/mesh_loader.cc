#include "mavis/sim/mesh_loader.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <string>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include "mavis/base/errors.h"

namespace mavis::sim {
namespace {

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return out;
}

void CollectMeshes(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& T_parent,
                   double scale, std::vector<Mesh>* meshes) {
  const Eigen::Matrix4d T = T_parent * ToEigen(node.mTransformation);
  const Eigen::Matrix3d normal_matrix = T.topLeftCorner<3, 3>().inverse().transpose();
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& in = *scene.mMeshes[node.mMeshes[k]];
    Mesh mesh;
    mesh.name = in.mName.length > 0 ? std::string(in.mName.C_Str())
                                    : "mesh" + std::to_string(meshes->size());
    for (unsigned i = 0; i < in.mNumVertices; ++i) {
      const aiVector3D& v = in.mVertices[i];
      const Eigen::Vector4d p = T * Eigen::Vector4d(v.x, v.y, v.z, 1.0);
      mesh.vertices.push_back((scale * p.head<3>()).cast<float>());
      if (in.HasNormals()) {
        const aiVector3D& n = in.mNormals[i];
        mesh.normals.push_back(
            (normal_matrix * Eigen::Vector3d(n.x, n.y, n.z)).normalized().cast<float>());
      }
      if (in.HasTextureCoords(0)) {
        const aiVector3D& t = in.mTextureCoords[0][i];
        // Files put v = 0 at the bottom of the image; our images have row 0 on top.
        mesh.uvs.emplace_back(t.x, 1.0f - t.y);
      }
    }
    for (unsigned f = 0; f < in.mNumFaces; ++f) {
      const aiFace& face = in.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      mesh.triangles.emplace_back(face.mIndices[0], face.mIndices[1], face.mIndices[2]);
    }
    if (T.topLeftCorner<3, 3>().determinant() < 0) {
      for (Eigen::Vector3i& t : mesh.triangles) std::swap(t.y(), t.z());
    }
    if (!mesh.triangles.empty()) meshes->push_back(std::move(mesh));
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    CollectMeshes(scene, *node.mChildren[c], T, scale, meshes);
  }
}

// assimp 5.2 loops forever on some PLY files whose header never ends; a PLY header must start
// with "ply" and end with "end_header" within its first 64 KB.
void CheckPlyHeader(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".ply") return;
  std::ifstream in(path, std::ios::binary);
  std::string head(65536, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  if (head.rfind("ply", 0) != 0 || head.find("end_header") == std::string::npos) {
    throw InputError(path, 1,
                     "not a PLY file: the header must start with 'ply' and end with "
                     "'end_header'");
  }
}

}  // namespace

void MeshLoadOptions::Check() const { MAVIS_CHECK_OPTION_GT(scale, 0.0); }

std::vector<Mesh> LoadMeshFile(const std::filesystem::path& path, const MeshLoadOptions& options) {
  options.Check();
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "mesh file does not exist");
  CheckPlyHeader(path);
  Assimp::Importer importer;
  unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType;
  if (options.smooth_normals) flags |= aiProcess_GenSmoothNormals;
  const aiScene* scene = importer.ReadFile(path.string(), flags);
  if (scene == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 ||
      scene->mRootNode == nullptr) {
    throw InputError(path, 0, std::string("cannot read mesh: ") + importer.GetErrorString());
  }
  std::vector<Mesh> meshes;
  CollectMeshes(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), options.scale, &meshes);
  if (meshes.empty()) throw InputError(path, 0, "mesh file holds no triangles");
  return meshes;
}

}  // namespace mavis::sim
