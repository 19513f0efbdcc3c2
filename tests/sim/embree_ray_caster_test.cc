#include "mavis/sim/embree_ray_caster.h"

#include <gtest/gtest.h>

#include "mavis/sim/mesh_primitives.h"
#include "mavis/sim/scene_builder.h"
#include "test_support.h"

namespace mavis::sim {
namespace {

using mavis::testing::MatrixNear;

Scene BoxAndBall() {
  SceneBuilder b("test");
  const int m = b.AddMaterial("m", -1);
  b.AddMesh("ground", MakeQuad({20, 20}), m, SE3d());
  b.AddMesh("box", MakeBox({1, 1, 1}), m, SE3d(SO3d::RotZ(0.3), Eigen::Vector3d(3, 0, 0.5)));
  b.AddMesh("mover", MakeBox({0.5, 0.5, 0.5}), m, SE3d(SO3d(), Eigen::Vector3d(0, 3, 1)), true);
  return std::move(b).Build();
}

TEST(EmbreeRayCaster, CastsHitGroundAndBoxAtAnalyticDistances) {
  const Scene scene = BoxAndBall();
  const EmbreeRayCaster caster(scene);
  const auto down = caster.Cast({1.0, 1.0, 2.5}, {0, 0, -5}, 100);  // direction need not be unit
  ASSERT_TRUE(down.has_value());
  EXPECT_EQ(down->mesh_index, 0);
  EXPECT_NEAR(down->distance_m, 2.5, 1e-6);
  EXPECT_THAT(down->normal_world, MatrixNear(Eigen::Vector3d::UnitZ(), 1e-6));
  EXPECT_THAT(down->point_world, MatrixNear(Eigen::Vector3d(1, 1, 0), 1e-6));
  // Along the box's own x axis its face is 0.5 m from the centre.
  const Eigen::Vector3d axis = SO3d::RotZ(0.3) * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d centre(3, 0, 0.5);
  const auto side = caster.Cast(centre - 2.0 * axis, axis, 100);
  ASSERT_TRUE(side.has_value());
  EXPECT_EQ(side->mesh_index, 1);
  EXPECT_NEAR(side->distance_m, 1.5, 1e-6);
  EXPECT_THAT(side->normal_world, MatrixNear(-axis, 1e-6));
  EXPECT_FALSE(caster.Cast({0, 0, 1}, {0, 0, 1}, 100).has_value());
  EXPECT_FALSE(caster.Cast({1, 1, 2.5}, {0, 0, -1}, 2.0).has_value());  // beyond max distance
}

TEST(EmbreeRayCaster, VisibleAndMovingMeshes) {
  Scene scene = BoxAndBall();
  EmbreeRayCaster caster(scene);
  EXPECT_TRUE(caster.Visible({0, 0, 0}, {0, 0, 5}));       // starts on the ground: still visible
  EXPECT_FALSE(caster.Visible({1, 0, 0.5}, {5, 0, 0.5}));  // through the box
  EXPECT_FALSE(caster.Visible({0, 0, 1}, {0, 6, 1}));      // through the mover
  caster.SetMeshPose(2, SE3d(SO3d(), Eigen::Vector3d(-5, -5, 1)));
  EXPECT_TRUE(caster.Visible({0, 0, 1}, {0, 6, 1}));
  const auto hit = caster.Cast({-5, -8, 1}, {0, 1, 0}, 100);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->mesh_index, 2);
  EXPECT_NEAR(hit->distance_m, 2.75, 1e-6);
  scene.meshes[2].T_world_mesh = SE3d(SO3d(), Eigen::Vector3d(0, 3, 1));
  caster.UpdateMovingMeshes(scene);
  EXPECT_FALSE(caster.Visible({0, 0, 1}, {0, 6, 1}));
  EXPECT_THROW(caster.SetMeshPose(1, SE3d()), std::logic_error);  // static mesh
}

}  // namespace
}  // namespace mavis::sim
