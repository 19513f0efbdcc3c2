// Scene building: primitives, generators, YAML descriptions and mesh files.

#include <fstream>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "mavis/base/errors.h"
#include "mavis/sim/mesh_loader.h"
#include "mavis/sim/mesh_primitives.h"
#include "mavis/sim/scene_builder.h"
#include "mavis/sim/scene_generators.h"
#include "mavis/sim/scene_yaml.h"
#include "test_support.h"

namespace mavis::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Sum over triangles of (centroid . area-weighted normal) / 3 = enclosed volume (divergence
// theorem); positive when every face winds counter-clockwise seen from outside.
double SignedVolume(const Mesh& mesh) {
  double volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

TEST(MeshPrimitives, BoxIsClosedOutwardAndUvsAreInMetres) {
  const Mesh box = MakeBox({2.0, 3.0, 4.0}, {.texture_size_m = {0.5, 0.5}});
  EXPECT_EQ(box.triangles.size(), 12u);
  EXPECT_NEAR(SignedVolume(box), 24.0, 1e-5);
  for (size_t i = 0; i < box.vertices.size(); ++i) {
    // Normals point away from the centre.
    EXPECT_GT(box.normals[i].dot(box.vertices[i]), 0.0f);
  }
  float max_u = 0.0f;
  for (const Eigen::Vector2f& uv : box.uvs) max_u = std::max(max_u, uv.x());
  EXPECT_FLOAT_EQ(max_u, 3.0f / 0.5f);  // the 3 m side holds six 0.5 m repeats
  const Mesh room = MakeBox({2.0, 3.0, 4.0}, {}, /*inward=*/true);
  EXPECT_NEAR(SignedVolume(room), -24.0, 1e-5);
}

TEST(MeshPrimitives, CylinderVolumeAndQuadOrientation) {
  const Mesh c = MakeCylinder(0.5, 2.0, 64);
  EXPECT_NEAR(SignedVolume(c), std::numbers::pi * 0.25 * 2.0, 0.01);
  const Mesh q = MakeQuad({2.0, 1.0});
  ASSERT_EQ(q.triangles.size(), 2u);
  const Eigen::Vector3f n =
      (q.vertices[q.triangles[0][1]] - q.vertices[q.triangles[0][0]])
          .cross(q.vertices[q.triangles[0][2]] - q.vertices[q.triangles[0][0]]);
  EXPECT_GT(n.z(), 0.0f);
  // v runs down the image: the top edge (+y) has v = 0.
  for (size_t i = 0; i < q.vertices.size(); ++i) {
    EXPECT_FLOAT_EQ(q.uvs[i].y(), q.vertices[i].y() > 0 ? 0.0f : 1.0f);
  }
}

TEST(SceneGenerators, BuildEveryBuiltinScene) {
  for (const std::string& name : BuiltinSceneNames()) {
    const Scene scene = MakeBuiltinScene(name, {.seed = 4, .texel_scale = 0.1});
    EXPECT_EQ(scene.name, name);
    EXPECT_GT(scene.num_triangles(), 50) << name;
    EXPECT_NO_THROW(CheckScene(scene));
  }
  const Eigen::AlignedBox3d room = MakeRoomScene({.texel_scale = 0.1}).Bounds();
  EXPECT_NEAR(room.sizes().x(), 10.0, 1e-3);
  EXPECT_NEAR(room.sizes().y(), 8.0, 1e-3);
  EXPECT_NEAR(room.sizes().z(), 3.0, 1e-3);
  EXPECT_THAT([] { MakeBuiltinScene("castle"); },
              ThrowsMessage<InvalidOptions>(HasSubstr("known: room, floor, arena, structure")));
}

TEST(SceneGenerators, SameSeedSameSceneOtherSeedOtherScene) {
  const Scene a = MakeRoomScene({.seed = 9, .texel_scale = 0.1});
  const Scene b = MakeRoomScene({.seed = 9, .texel_scale = 0.1});
  const Scene c = MakeRoomScene({.seed = 10, .texel_scale = 0.1});
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t i = 0; i < a.meshes.size(); ++i) {
    EXPECT_EQ(a.meshes[i].vertices, b.meshes[i].vertices);
  }
  for (size_t i = 0; i < a.textures.size(); ++i) {
    EXPECT_EQ(cv::norm(a.textures[i].image, b.textures[i].image, cv::NORM_INF), 0.0);
  }
  EXPECT_NE(a.Bounds().sizes().norm() + a.num_triangles(), 0.0);
  bool differs = a.meshes.size() != c.meshes.size();
  for (size_t i = 0; !differs && i < a.meshes.size(); ++i) {
    differs = a.meshes[i].vertices != c.meshes[i].vertices ||
              a.meshes[i].T_world_mesh.matrix() != c.meshes[i].T_world_mesh.matrix();
  }
  EXPECT_TRUE(differs);
}

TEST(SceneGenerators, ArenaHasOneMovingTargetAndStructureHasGroundTruth) {
  const Scene arena = MakeArenaScene({.texel_scale = 0.1});
  int moving = 0;
  for (const Mesh& m : arena.meshes) {
    if (m.moving) {
      ++moving;
      EXPECT_EQ(m.name, "target");
    }
  }
  EXPECT_EQ(moving, 1);
  const Scene structure = MakeStructureScene({.texel_scale = 0.1});
  const WorldMesh truth = StructureGroundTruth(structure);
  EXPECT_GT(truth.triangles.size(), 60u);
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : truth.vertices) box.extend(v);
  EXPECT_NEAR(box.min().z(), 0.0, 1e-6);  // walls stand on the ground
  EXPECT_GT(box.max().z(), 5.5);          // chimney above the 5 m ridge
  EXPECT_GT(box.max().x(), 8.0);          // the gate east of the house
  for (const Eigen::Vector3i& t : truth.triangles) {
    EXPECT_LT(t.maxCoeff(), static_cast<int>(truth.vertices.size()));
  }
}

constexpr const char* kGoodYaml = R"(name: test_scene
lighting: {sun_direction: [0, 0, 1], sun_intensity: 0.5, ambient_intensity: 0.5, shadows: true}
textures:
  - {name: bricks, kind: brick, seed: 2, size_m: [2, 1], texels_per_metre: 64}
materials:
  - {name: wall, texture: bricks, albedo: [1, 0.9, 0.8]}
  - {name: paint}
meshes:
  - {name: box1, primitive: box, size: [1, 2, 3], material: wall, position: [1, 2, 3],
     rotation_rpy_deg: [0, 0, 90]}
  - {name: post, primitive: cylinder, radius: 0.2, height: 2, segments: 8, material: paint}
  - {name: sign, primitive: quad, size: [1, 0.5], material: wall, moving: true}
)";

TEST(SceneYaml, ParsesPrimitivesMaterialsAndTextures) {
  const auto path = mavis::testing::WriteTestFile("scene.yaml", kGoodYaml);
  const Scene scene = LoadSceneYaml(path);
  EXPECT_EQ(scene.name, "test_scene");
  ASSERT_EQ(scene.meshes.size(), 3u);
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].image.size(), cv::Size(128, 64));
  EXPECT_EQ(scene.materials[1].texture, -1);
  EXPECT_TRUE(scene.lighting.shadows);
  EXPECT_TRUE(scene.meshes[2].moving);
  EXPECT_THAT(scene.meshes[0].T_world_mesh.translation(),
              mavis::testing::MatrixNear(Eigen::Vector3d(1, 2, 3), 1e-12));
  // Yaw 90 degrees: the box's x axis points along world y.
  EXPECT_THAT((scene.meshes[0].T_world_mesh.rotation() * Eigen::Vector3d::UnitX()).eval(),
              mavis::testing::MatrixNear(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_EQ(scene.meshes[1].triangles.size(), 8u * 4u);
}

TEST(SceneYaml, StartsFromABuiltinScene) {
  const auto path = mavis::testing::WriteTestFile(
      "based.yaml",
      "base: {generator: arena, seed: 2, texel_scale: 0.1}\n"
      "meshes:\n"
      "  - {name: extra, primitive: box, size: [1, 1, 1], material: obstacle}\n");
  const Scene scene = LoadSceneYaml(path);
  EXPECT_EQ(scene.name, "arena");
  EXPECT_EQ(scene.meshes.back().name, "extra");
}

void ExpectYamlError(const std::string& text, const std::string& where, const std::string& what) {
  const auto path = mavis::testing::WriteTestFile("bad.yaml", text);
  EXPECT_THAT([&] { LoadSceneYaml(path); },
              ThrowsMessage<InputError>(::testing::AllOf(HasSubstr(where), HasSubstr(what))))
      << text;
}

TEST(SceneYaml, ErrorsNameFileAndLine) {
  ExpectYamlError(
      "name: x\nmeshes:\n  - {name: a, primitive: box, size: [1, 1, 1],\n"
      "     material: m, colour: red}\n",
      "bad.yaml:4", "unknown key 'colour' in mesh");
  ExpectYamlError(
      "materials:\n  - {name: m}\nmeshes:\n  - {name: a, primitive: box, size: [1, 1],"
      " material: m}\n",
      "bad.yaml:4", "'size' must be a list of 3 numbers");
  ExpectYamlError(
      "materials:\n  - {name: m}\nmeshes:\n  - {name: a, primitive: box, size: [1, 1, 1],"
      "\n     material: nope}\n",
      "bad.yaml:5", "unknown material 'nope'");
  ExpectYamlError("textures:\n  - {name: t, kind: marble}\n", "bad.yaml:2",
                  "unknown texture kind 'marble'");
  ExpectYamlError("textures:\n  - {name: t, kind: brick, texels_per_metre: abc}\n", "bad.yaml:2",
                  "'texels_per_metre' must be a number");
  ExpectYamlError("name: x\nlighting: [1, 2\n", "bad.yaml:", "YAML syntax");
  ExpectYamlError(
      "materials:\n  - {name: m}\nmeshes:\n  - {name: a, primitive: cone, material: m}\n",
      "bad.yaml:4", "unknown primitive 'cone'");
  ExpectYamlError("scenery: 1\n", "bad.yaml:1", "unknown key 'scenery' in scene");
  ExpectYamlError(
      "materials:\n  - {name: m}\nmeshes:\n  - {name: a, primitive: file, "
      "file: missing.obj, material: m}\n",
      "bad.yaml:4", "missing.obj");
  EXPECT_THAT([] { LoadSceneYaml("no/such/scene.yaml"); },
              ThrowsMessage<InputError>(HasSubstr("no/such/scene.yaml")));
}

constexpr const char* kTetrahedronObj = R"(# a tetrahedron
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
vt 0 0
vt 1 0
vt 0 1
f 1/1 3/3 2/2
f 1/1 2/2 4/3
f 1/1 4/3 3/2
f 2/2 3/3 4/1
)";

TEST(MeshLoader, LoadsObjAndPlyAndRejectsBrokenFiles) {
  const auto obj = mavis::testing::WriteTestFile("tet.obj", kTetrahedronObj);
  const std::vector<Mesh> meshes = LoadMeshFile(obj, {.scale = 2.0});
  ASSERT_EQ(meshes.size(), 1u);
  EXPECT_EQ(meshes[0].triangles.size(), 4u);
  EXPECT_NEAR(SignedVolume(meshes[0]), 8.0 / 6.0, 1e-5);  // scaled by 2: volume x 8
  const auto ply = mavis::testing::WriteTestFile(
      "tri.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(LoadMeshFile(ply)[0].triangles.size(), 1u);
  const auto junk = mavis::testing::WriteTestFile("junk.ply", "ply\nformat ascii 1.0\nbroken\n");
  EXPECT_THAT([&] { LoadMeshFile(junk); }, ThrowsMessage<InputError>(HasSubstr("junk.ply")));
  EXPECT_THAT([] { LoadMeshFile("missing.glb"); },
              ThrowsMessage<InputError>(HasSubstr("missing.glb")));
}

}  // namespace
}  // namespace mavis::sim
