#include "mavis/sim/scene_generators.h"

#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/sim/internal/scene_parts.h"
#include "mavis/sim/mesh_primitives.h"
#include "mavis/sim/scene_builder.h"

namespace mavis::sim {
namespace {

using internal::AddBoxOnFloor;
using internal::AddChair;
using internal::AddPoster;
using internal::AddShelf;
using internal::AddTable;
using internal::CeilingPose;
using internal::FloorPose;
using internal::TextureFor;
using internal::UvFor;
using internal::WallPose;

constexpr double kPi = std::numbers::pi;

// Texture seeds derive from the scene seed and a per-surface stream, so adding a surface does
// not change the others.
struct Seeds {
  Rng rng;
  std::uint64_t Next() { return rng.NextU64(); }
};

// A textured surface: a material with its own procedural texture covering size_m.
struct Surface {
  int material;
  UvMapping uv;
};

Surface AddSurfaceMaterial(SceneBuilder* b, const std::string& name, TextureKind kind,
                           const Eigen::Vector2d& size_m, double texels_per_metre,
                           std::uint64_t seed, const Eigen::Vector3f& albedo = {1, 1, 1}) {
  const ProceduralTextureOptions o = TextureFor(kind, size_m, texels_per_metre, seed);
  return {b->AddTexturedMaterial(name, o, albedo), UvFor(o)};
}

// The six surfaces of an indoor box-shaped space: floor, ceiling and four walls facing inward.
void AddWalls(SceneBuilder* b, const Eigen::Vector3d& size_m, const Surface (&walls)[4]) {
  const double hx = size_m.x() / 2;
  const double hy = size_m.y() / 2;
  const double hz = size_m.z() / 2;
  b->AddMesh("wall_north", MakeQuad({size_m.x(), size_m.z()}, walls[0].uv), walls[0].material,
             WallPose({0, hy, hz}, {0, -1, 0}));
  b->AddMesh("wall_south", MakeQuad({size_m.x(), size_m.z()}, walls[1].uv), walls[1].material,
             WallPose({0, -hy, hz}, {0, 1, 0}));
  b->AddMesh("wall_east", MakeQuad({size_m.y(), size_m.z()}, walls[2].uv), walls[2].material,
             WallPose({hx, 0, hz}, {-1, 0, 0}));
  b->AddMesh("wall_west", MakeQuad({size_m.y(), size_m.z()}, walls[3].uv), walls[3].material,
             WallPose({-hx, 0, hz}, {1, 0, 0}));
}

}  // namespace

void SceneGeneratorOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(texel_scale, 0.0);
  MAVIS_CHECK_OPTION_LE(texel_scale, 4.0);
}

Scene MakeRoomScene(const SceneGeneratorOptions& options) {
  options.Check();
  const double s = options.texel_scale;
  Rng rng(options.seed);
  Seeds seeds{Rng(options.seed).Fork(1)};
  SceneBuilder b("room");
  const Eigen::Vector3d room(10.0, 8.0, 3.0);

  const TextureKind floor_kinds[] = {TextureKind::kWood, TextureKind::kTiles, TextureKind::kCarpet};
  const Surface floor = AddSurfaceMaterial(&b, "floor", floor_kinds[rng.UniformInt(0, 2)],
                                           {room.x(), room.y()}, 160 * s, seeds.Next());
  b.AddMesh("floor", MakeQuad({room.x(), room.y()}, floor.uv), floor.material,
            FloorPose({0, 0, 0}));
  const Surface ceiling =
      AddSurfaceMaterial(&b, "ceiling", TextureKind::kNoise, {room.x(), room.y()}, 80 * s,
                         seeds.Next(), {1.1f, 1.1f, 1.1f});
  b.AddMesh("ceiling", MakeQuad({room.x(), room.y()}, ceiling.uv), ceiling.material,
            CeilingPose({0, 0, room.z()}));
  const Surface walls[4] = {
      AddSurfaceMaterial(&b, "wall_brick", TextureKind::kBrick, {room.x(), room.z()}, 160 * s,
                         seeds.Next()),
      AddSurfaceMaterial(&b, "wall_plaster", TextureKind::kNoise, {room.x(), room.z()}, 128 * s,
                         seeds.Next()),
      AddSurfaceMaterial(&b, "wall_plain", TextureKind::kPlain, {room.y(), room.z()}, 32 * s,
                         seeds.Next()),
      AddSurfaceMaterial(&b, "wall_tiles", TextureKind::kTiles, {room.y(), room.z()}, 128 * s,
                         seeds.Next()),
  };
  AddWalls(&b, room, walls);

  // Posters on every wall at eye height; the plain wall gets the most, as it has no texture.
  struct WallSpan {
    Eigen::Vector3d origin, along, normal;
    double length;
    int posters;
  };
  const WallSpan spans[] = {
      {{-5, 3.99, 0}, {1, 0, 0}, {0, -1, 0}, 10.0, 2},
      {{5, -3.99, 0}, {-1, 0, 0}, {0, 1, 0}, 10.0, 3},
      {{4.99, 4, 0}, {0, -1, 0}, {-1, 0, 0}, 8.0, 4},
      {{-4.99, -4, 0}, {0, 1, 0}, {1, 0, 0}, 8.0, 2},
  };
  int poster = 0;
  for (const WallSpan& w : spans) {
    for (int k = 0; k < w.posters; ++k) {
      const Eigen::Vector2d size(rng.Uniform(0.5, 1.1), rng.Uniform(0.6, 0.9));
      const double along = w.length * (k + 0.5 + rng.Uniform(-0.15, 0.15)) / w.posters;
      const Eigen::Vector3d centre =
          w.origin + along * w.along + Eigen::Vector3d(0, 0, rng.Uniform(1.4, 1.9));
      AddPoster(&b, fmt::format("poster{}", poster++), size, centre, w.normal, 400 * s,
                seeds.Next());
    }
  }

  const Surface wood = AddSurfaceMaterial(&b, "furniture_wood", TextureKind::kWood, {2, 2}, 256 * s,
                                          seeds.Next(), {0.9f, 0.85f, 0.8f});
  const Surface fabric =
      AddSurfaceMaterial(&b, "fabric", TextureKind::kCarpet, {2, 2}, 256 * s, seeds.Next());
  const ProceduralTextureOptions book_texture =
      TextureFor(TextureKind::kNoise, {1, 1}, 256 * s, seeds.Next());
  const int book_tex = b.AddProceduralTexture("books", book_texture);
  std::vector<int> books;
  const Eigen::Vector3f book_colours[] = {{0.9f, 0.3f, 0.25f},  {0.3f, 0.5f, 0.9f},
                                          {0.95f, 0.85f, 0.3f}, {0.35f, 0.75f, 0.4f},
                                          {0.8f, 0.8f, 0.8f},   {0.5f, 0.3f, 0.6f}};
  for (int k = 0; k < 6; ++k)
    books.push_back(b.AddMaterial(fmt::format("book{}", k), book_tex, book_colours[k]));
  const UvMapping book_uv = UvFor(book_texture);

  // A rug, two tables with chairs, shelves on the north wall, cabinets, a bin.
  const Surface rug =
      AddSurfaceMaterial(&b, "rug", TextureKind::kCarpet, {3.0, 2.0}, 200 * s, seeds.Next());
  b.AddMesh("rug", MakeQuad({3.0, 2.0}, rug.uv), rug.material,
            FloorPose({rng.Uniform(-1, 1), rng.Uniform(-1, 0), 0.004}, rng.Uniform(-0.3, 0.3)));
  for (int t = 0; t < 2; ++t) {
    const Eigen::Vector3d base(-2.5 + 5.0 * t + rng.Uniform(-0.5, 0.5), rng.Uniform(-1.5, 0.5), 0);
    const double yaw = rng.Uniform(-0.4, 0.4);
    AddTable(&b, fmt::format("table{}", t), {1.6, 0.8}, 0.75, wood.material, wood.uv, base, yaw);
    for (int c = 0; c < 2; ++c) {
      const double side = c == 0 ? -1.0 : 1.0;
      const Eigen::Vector3d offset = SO3d::RotZ(yaw) * Eigen::Vector3d(0, side * 0.65, 0);
      AddChair(&b, fmt::format("table{}/chair{}", t, c), fabric.material, fabric.uv, base + offset,
               yaw - side * kPi / 2 + rng.Uniform(-0.3, 0.3));
    }
  }
  for (int k = 0; k < 3; ++k) {
    AddShelf(&b, fmt::format("shelf{}", k), {1.2, 0.35, 2.0}, 5, wood.material, books, book_uv,
             {-3.6 + 1.4 * k, 3.78, 0}, kPi, rng);
  }
  const Surface cabinet = AddSurfaceMaterial(&b, "cabinet", TextureKind::kTiles, {2, 2}, 256 * s,
                                             seeds.Next(), {0.9f, 0.9f, 1.0f});
  for (int k = 0; k < 3; ++k) {
    AddBoxOnFloor(&b, fmt::format("cabinet{}", k),
                  {rng.Uniform(0.5, 0.9), 0.5, rng.Uniform(0.7, 1.2)}, cabinet.material,
                  UvMapping{cabinet.uv.texture_size_m, {rng.Uniform(0, 2), rng.Uniform(0, 2)}},
                  {-4.6 + 0.3 * k, -3.0 + 1.4 * k + rng.Uniform(-0.2, 0.2), 0}, kPi / 2);
  }
  const Surface metal = AddSurfaceMaterial(&b, "bin", TextureKind::kAsphalt, {2, 1}, 256 * s,
                                           seeds.Next(), {0.8f, 0.9f, 1.0f});
  b.AddMesh("bin", MakeCylinder(0.2, 0.5, 24, metal.uv), metal.material,
            SE3d(SO3d(), Eigen::Vector3d(rng.Uniform(3.5, 4.3), rng.Uniform(-3.5, -2.5), 0.25)));
  b.AddMesh(
      "pillar", MakeCylinder(0.25, room.z(), 32, wood.uv), wood.material,
      SE3d(SO3d(), Eigen::Vector3d(rng.Uniform(1.0, 2.0), rng.Uniform(1.5, 2.5), room.z() / 2)));
  Scene scene = std::move(b).Build();
  scene.lighting.sun_direction_world = Eigen::Vector3d(0.4, -0.3, 1.0).normalized();
  scene.lighting.sun_intensity = 0.45;
  scene.lighting.ambient_intensity = 0.6;
  return scene;
}

Scene MakeFloorScene(const SceneGeneratorOptions& options) {
  options.Check();
  const double s = options.texel_scale;
  Rng rng(options.seed);
  Seeds seeds{Rng(options.seed).Fork(1)};
  SceneBuilder b("floor");
  // Nine 8 m patches, each with its own kind and seed, so the floor never repeats.
  const TextureKind kinds[] = {TextureKind::kNoise,   TextureKind::kCarpet, TextureKind::kAsphalt,
                               TextureKind::kWood,    TextureKind::kTiles,  TextureKind::kNoise,
                               TextureKind::kAsphalt, TextureKind::kCarpet, TextureKind::kGrass};
  const double patch = 8.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int k = 3 * i + j;
      const Surface surface = AddSurfaceMaterial(&b, fmt::format("floor{}", k), kinds[k],
                                                 {patch, patch}, 128 * s, seeds.Next());
      b.AddMesh(fmt::format("floor{}", k), MakeQuad({patch, patch}, surface.uv), surface.material,
                FloorPose({(j - 1) * patch, (i - 1) * patch, 0}));
    }
  }
  // Low-texture patches: plain mats flush with the floor.
  const Surface plain =
      AddSurfaceMaterial(&b, "plain", TextureKind::kPlain, {2, 2}, 32 * s, seeds.Next());
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d size(rng.Uniform(1.0, 2.0), rng.Uniform(1.0, 2.0));
    b.AddMesh(fmt::format("plain_patch{}", k), MakeQuad(size, plain.uv), plain.material,
              FloorPose({rng.Uniform(-9, 9), rng.Uniform(-9, 9), 0.003}, rng.Uniform(0, kPi)));
  }
  // Steps and boxes: height changes under a downward camera.
  const Surface step =
      AddSurfaceMaterial(&b, "steps", TextureKind::kTiles, {4, 4}, 160 * s, seeds.Next());
  const Surface crate =
      AddSurfaceMaterial(&b, "boxes", TextureKind::kNoise, {4, 4}, 160 * s, seeds.Next());
  const Eigen::Vector3d stair_base(rng.Uniform(2, 5), rng.Uniform(-5, -2), 0);
  for (int k = 0; k < 3; ++k) {
    AddBoxOnFloor(&b, fmt::format("step{}", k), {2.4 - 0.6 * k, 2.0, 0.15 * (k + 1)}, step.material,
                  step.uv, stair_base + Eigen::Vector3d(0.3 * k, 0, 0), 0.0);
  }
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d size(rng.Uniform(0.4, 1.2), rng.Uniform(0.4, 1.2), rng.Uniform(0.1, 0.5));
    AddBoxOnFloor(&b, fmt::format("box{}", k), size, crate.material,
                  UvMapping{crate.uv.texture_size_m, {rng.Uniform(0, 4), rng.Uniform(0, 4)}},
                  {rng.Uniform(-10, 10), rng.Uniform(-10, 10), 0}, rng.Uniform(0, kPi));
  }
  Scene scene = std::move(b).Build();
  scene.lighting.ambient_intensity = 0.55;
  scene.lighting.sun_intensity = 0.5;
  return scene;
}

Scene MakeArenaScene(const SceneGeneratorOptions& options) {
  options.Check();
  const double s = options.texel_scale;
  Rng rng(options.seed);
  Seeds seeds{Rng(options.seed).Fork(1)};
  SceneBuilder b("arena");
  const Eigen::Vector3d arena(16.0, 12.0, 4.0);
  const Surface floor = AddSurfaceMaterial(&b, "floor", TextureKind::kCarpet,
                                           {arena.x(), arena.y()}, 128 * s, seeds.Next());
  b.AddMesh("floor", MakeQuad({arena.x(), arena.y()}, floor.uv), floor.material,
            FloorPose({0, 0, 0}));
  const Surface ceiling = AddSurfaceMaterial(&b, "ceiling", TextureKind::kNoise,
                                             {arena.x(), arena.y()}, 48 * s, seeds.Next());
  b.AddMesh("ceiling", MakeQuad({arena.x(), arena.y()}, ceiling.uv), ceiling.material,
            CeilingPose({0, 0, arena.z()}));
  const Surface walls[4] = {
      AddSurfaceMaterial(&b, "wall_north", TextureKind::kBrick, {arena.x(), arena.z()}, 128 * s,
                         seeds.Next()),
      AddSurfaceMaterial(&b, "wall_south", TextureKind::kNoise, {arena.x(), arena.z()}, 128 * s,
                         seeds.Next()),
      AddSurfaceMaterial(&b, "wall_east", TextureKind::kTiles, {arena.y(), arena.z()}, 128 * s,
                         seeds.Next()),
      AddSurfaceMaterial(&b, "wall_west", TextureKind::kBrick, {arena.y(), arena.z()}, 128 * s,
                         seeds.Next(), {0.8f, 0.9f, 1.0f}),
  };
  AddWalls(&b, arena, walls);
  for (int k = 0; k < 6; ++k) {
    AddPoster(&b, fmt::format("poster{}", k), {1.2, 0.9},
              {-6.0 + 2.4 * k, -arena.y() / 2 + 0.01, 2.0}, {0, 1, 0}, 300 * s, seeds.Next());
  }
  // Obstacles on a jittered grid, keeping the centre free for the target.
  const Surface crate =
      AddSurfaceMaterial(&b, "obstacle", TextureKind::kWood, {2, 2}, 200 * s, seeds.Next());
  const Surface pillar =
      AddSurfaceMaterial(&b, "pillar", TextureKind::kAsphalt, {3, 4}, 160 * s, seeds.Next());
  int obstacle = 0;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      if (i == 0 && j == 0) continue;
      const Eigen::Vector3d base(i * 4.5 + rng.Uniform(-0.8, 0.8), j * 3.5 + rng.Uniform(-0.6, 0.6),
                                 0);
      if ((i + j) % 2 == 0) {
        const Eigen::Vector3d size(rng.Uniform(0.6, 1.4), rng.Uniform(0.6, 1.4),
                                   rng.Uniform(0.6, 2.0));
        AddBoxOnFloor(&b, fmt::format("obstacle{}", obstacle++), size, crate.material,
                      UvMapping{crate.uv.texture_size_m, {rng.Uniform(0, 2), rng.Uniform(0, 2)}},
                      base, rng.Uniform(0, kPi));
      } else {
        const double r = rng.Uniform(0.2, 0.45);
        b.AddMesh(fmt::format("obstacle{}", obstacle++), MakeCylinder(r, arena.z(), 32, pillar.uv),
                  pillar.material, SE3d(SO3d(), base + Eigen::Vector3d(0, 0, arena.z() / 2)));
      }
    }
  }
  const ProceduralTextureOptions target_texture =
      TextureFor(TextureKind::kPoster, {2.0 * kPi * 0.3, 1.2}, 400 * s, seeds.Next());
  const int target_material = b.AddTexturedMaterial("target", target_texture);
  b.AddMesh("target", MakeCylinder(0.3, 1.2, 48, UvFor(target_texture)), target_material,
            SE3d(SO3d(), Eigen::Vector3d(0, 0, 0.6)), /*moving=*/true);
  Scene scene = std::move(b).Build();
  scene.lighting.ambient_intensity = 0.55;
  scene.lighting.sun_intensity = 0.5;
  return scene;
}

Scene MakeStructureScene(const SceneGeneratorOptions& options) {
  options.Check();
  const double s = options.texel_scale;
  Rng rng(options.seed);
  Seeds seeds{Rng(options.seed).Fork(1)};
  SceneBuilder b("structure");
  const Surface grass =
      AddSurfaceMaterial(&b, "ground", TextureKind::kGrass, {20, 20}, 96 * s, seeds.Next());
  b.AddMesh("ground", MakeQuad({60, 60}, grass.uv), grass.material, FloorPose({0, 0, 0}));
  const Surface path =
      AddSurfaceMaterial(&b, "path", TextureKind::kAsphalt, {2.5, 16}, 128 * s, seeds.Next());
  b.AddMesh("path", MakeQuad({2.5, 16}, path.uv), path.material, FloorPose({0, -11, 0.003}));

  // House: walls box 8 x 6 x 3 m centred at the origin, a gabled roof with 0.5 m overhangs
  // (ridge along x at 5 m), gable triangles and a chimney through the south roof slope.
  const double wx = 8.0, wy = 6.0, wz = 3.0, ridge = 2.0, overhang = 0.5, slab = 0.12;
  const Surface brick =
      AddSurfaceMaterial(&b, "house_walls", TextureKind::kBrick, {8, 4}, 160 * s, seeds.Next());
  b.AddMesh("structure/walls", MakeBox({wx, wy, wz}, brick.uv), brick.material,
            SE3d(SO3d(), Eigen::Vector3d(0, 0, wz / 2)));
  const double half_span = wy / 2 + overhang;
  const double pitch = std::atan2(ridge, wy / 2);
  const double slope_len = half_span / std::cos(pitch);
  const Surface roof = AddSurfaceMaterial(&b, "roof", TextureKind::kTiles, {9, 5}, 128 * s,
                                          seeds.Next(), {0.75f, 0.45f, 0.4f});
  for (int side : {-1, 1}) {
    // The slab's top face passes through the ridge line; its lower edge overhangs the wall.
    const SO3d R = SO3d::RotX(-side * pitch);
    const Eigen::Vector3d centre_top(0, side * half_span / 2,
                                     wz + ridge - half_span / 2 * std::tan(pitch));
    const Eigen::Vector3d centre = centre_top - R * Eigen::Vector3d(0, 0, slab / 2);
    b.AddMesh(side < 0 ? "structure/roof_south" : "structure/roof_north",
              MakeBox({wx + 2 * overhang, slope_len, slab}, roof.uv), roof.material,
              SE3d(R, centre));
  }
  // Gables: triangles closing the roof at both ends (slightly inset under the slabs).
  for (int side : {-1, 1}) {
    Mesh gable;
    const float x = static_cast<float>(side * wx / 2);
    gable.vertices = {{x, static_cast<float>(-wy / 2), static_cast<float>(wz)},
                      {x, static_cast<float>(wy / 2), static_cast<float>(wz)},
                      {x, 0.0f, static_cast<float>(wz + ridge - 0.02)}};
    const Eigen::Vector3f n(static_cast<float>(side), 0, 0);
    gable.normals = {n, n, n};
    gable.uvs = {
        {0.0f, 0.5f}, {static_cast<float>(wy / 8), 0.5f}, {static_cast<float>(wy / 16), 0.0f}};
    gable.triangles = {side > 0 ? Eigen::Vector3i(0, 1, 2) : Eigen::Vector3i(0, 2, 1)};
    b.AddMesh(side < 0 ? "structure/gable_west" : "structure/gable_east", std::move(gable),
              brick.material, SE3d());
  }
  const Surface chimney = AddSurfaceMaterial(&b, "chimney", TextureKind::kBrick, {2, 2}, 200 * s,
                                             seeds.Next(), {0.9f, 0.8f, 0.8f});
  const double cx = rng.Uniform(-2.5, 2.5);
  const double cy = -1.2;
  const double roof_z = wz + ridge - std::abs(cy) * std::tan(pitch);
  b.AddMesh("structure/chimney", MakeBox({0.6, 0.6, 2.0}, chimney.uv), chimney.material,
            SE3d(SO3d(), Eigen::Vector3d(cx, cy, roof_z + 0.6)));
  // A door and windows, flush with the walls, give the facades some large-scale structure.
  const Surface wood = AddSurfaceMaterial(&b, "door", TextureKind::kWood, {1, 2.1}, 256 * s,
                                          seeds.Next(), {0.7f, 0.6f, 0.5f});
  b.AddMesh("structure/door", MakeQuad({1.0, 2.1}, wood.uv), wood.material,
            internal::WallPose({0, -wy / 2 - 0.01, 1.05}, {0, -1, 0}));
  const Surface glass = AddSurfaceMaterial(&b, "window", TextureKind::kPlain, {1, 1}, 32 * s,
                                           seeds.Next(), {0.35f, 0.45f, 0.55f});
  for (double x : {-2.6, 2.6}) {
    b.AddMesh(fmt::format("structure/window_s{}", x > 0 ? 1 : 0), MakeQuad({1.2, 1.0}, glass.uv),
              glass.material, internal::WallPose({x, -wy / 2 - 0.01, 1.7}, {0, -1, 0}));
    b.AddMesh(fmt::format("structure/window_n{}", x > 0 ? 1 : 0), MakeQuad({1.2, 1.0}, glass.uv),
              glass.material, internal::WallPose({x, wy / 2 + 0.01, 1.7}, {0, 1, 0}));
  }
  // Gate-like frame: two posts and a crossbar, 9 m east of the house.
  const Surface post = AddSurfaceMaterial(&b, "gate", TextureKind::kNoise, {2, 4}, 200 * s,
                                          seeds.Next(), {0.9f, 0.9f, 0.95f});
  const double gx = 9.0 + rng.Uniform(-0.5, 0.5);
  for (int side : {-1, 1}) {
    b.AddMesh(side < 0 ? "structure/gate_post0" : "structure/gate_post1",
              MakeBox({0.3, 0.3, 3.0}, post.uv), post.material,
              SE3d(SO3d(), Eigen::Vector3d(gx, side * 1.6, 1.5)));
  }
  b.AddMesh("structure/gate_bar", MakeBox({0.3, 3.8, 0.35}, post.uv), post.material,
            SE3d(SO3d(), Eigen::Vector3d(gx, 0, 3.0 + 0.175)));
  Scene scene = std::move(b).Build();
  scene.lighting.sun_direction_world = Eigen::Vector3d(0.5, -0.6, 0.8).normalized();
  scene.lighting.sun_intensity = 0.75;
  scene.lighting.ambient_intensity = 0.4;
  scene.lighting.shadows = true;
  return scene;
}

std::vector<std::string> BuiltinSceneNames() { return {"room", "floor", "arena", "structure"}; }

Scene MakeBuiltinScene(std::string_view name, const SceneGeneratorOptions& options) {
  if (name == "room") return MakeRoomScene(options);
  if (name == "floor") return MakeFloorScene(options);
  if (name == "arena") return MakeArenaScene(options);
  if (name == "structure") return MakeStructureScene(options);
  throw InvalidOptions(
      fmt::format("unknown scene '{}'; known: {}", name, fmt::join(BuiltinSceneNames(), ", ")));
}

WorldMesh ExtractWorldMesh(const Scene& scene, std::string_view name_prefix) {
  WorldMesh out;
  for (const Mesh& mesh : scene.meshes) {
    if (!std::string_view(mesh.name).starts_with(name_prefix)) continue;
    const int base = static_cast<int>(out.vertices.size());
    for (const Eigen::Vector3f& v : mesh.vertices) {
      out.vertices.push_back(mesh.T_world_mesh * v.cast<double>());
    }
    for (const Eigen::Vector3i& t : mesh.triangles) {
      out.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    }
  }
  return out;
}

WorldMesh StructureGroundTruth(const Scene& scene) { return ExtractWorldMesh(scene, "structure/"); }

}  // namespace mavis::sim
