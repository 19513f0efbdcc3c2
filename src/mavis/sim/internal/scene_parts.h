#pragma once

// Pieces the built-in scene generators share: wall placement, furniture and posters, and
// texture options sized for a surface.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/rng.h"
#include "mavis/geometry/se3.h"
#include "mavis/sim/mesh_primitives.h"
#include "mavis/sim/procedural_texture.h"
#include "mavis/sim/scene_builder.h"

namespace mavis::sim::internal {

// Texture options covering size_m at texels_per_metre (bake size capped at 4096 texels).
ProceduralTextureOptions TextureFor(TextureKind kind, const Eigen::Vector2d& size_m,
                                    double texels_per_metre, std::uint64_t seed);

// The uv mapping that shows `options` once over its physical extent.
UvMapping UvFor(const ProceduralTextureOptions& options, const Eigen::Vector2d& offset_m = {0, 0});

// The pose of a quad (MakeQuad) centred at `centre` whose normal is `normal` (horizontal) and
// whose +y axis points up (world +z).
SE3d WallPose(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal);
// A quad lying face up (normal +z) or face down.
SE3d FloorPose(const Eigen::Vector3d& centre, double yaw = 0.0);
SE3d CeilingPose(const Eigen::Vector3d& centre);

// A textured box whose bottom face centre is at `base` (yaw about z).
int AddBoxOnFloor(SceneBuilder* builder, const std::string& name, const Eigen::Vector3d& size_m,
                  int material, const UvMapping& uv, const Eigen::Vector3d& base, double yaw);

// A table (top plus four legs, one mesh) standing at `base`.
void AddTable(SceneBuilder* builder, const std::string& name, const Eigen::Vector2d& top_m,
              double height_m, int material, const UvMapping& uv, const Eigen::Vector3d& base,
              double yaw);
// A chair (seat, back, legs) standing at `base`, facing +x of its yaw.
void AddChair(SceneBuilder* builder, const std::string& name, int material, const UvMapping& uv,
              const Eigen::Vector3d& base, double yaw);
// A shelf unit with `levels` boards and books of random size and colour on every board.
void AddShelf(SceneBuilder* builder, const std::string& name, const Eigen::Vector3d& size_m,
              int levels, int board_material, const std::vector<int>& book_materials,
              const UvMapping& uv, const Eigen::Vector3d& base, double yaw, Rng& rng);
// A poster (own texture, seeded) hung `offset` in front of a wall.
void AddPoster(SceneBuilder* builder, const std::string& name, const Eigen::Vector2d& size_m,
               const Eigen::Vector3d& centre, const Eigen::Vector3d& wall_normal,
               double texels_per_metre, std::uint64_t seed);

}  // namespace mavis::sim::internal
