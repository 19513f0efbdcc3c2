#include "mavis/sim/internal/scene_parts.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::sim::internal {
namespace {

SE3d Yawed(const Eigen::Vector3d& base, double yaw) { return SE3d(SO3d::RotZ(yaw), base); }

// A box part of a compound mesh, given by its centre in the compound's frame.
void AppendBox(const Eigen::Vector3d& size_m, const Eigen::Vector3d& centre, const UvMapping& uv,
               Mesh* into) {
  Mesh part = MakeBox(size_m, uv);
  TransformMesh(SE3d(SO3d(), centre), &part);
  AppendMesh(part, into);
}

}  // namespace

ProceduralTextureOptions TextureFor(TextureKind kind, const Eigen::Vector2d& size_m,
                                    double texels_per_metre, std::uint64_t seed) {
  ProceduralTextureOptions o;
  o.kind = kind;
  o.seed = seed;
  const auto texels = [&](double metres) {
    return std::clamp(static_cast<int>(std::lround(metres * texels_per_metre)), 16, 4096);
  };
  o.width_px = texels(size_m.x());
  o.height_px = texels(size_m.y());
  // Capping the size keeps the physical extent: the density drops instead.
  o.texels_per_metre = std::min(o.width_px / size_m.x(), o.height_px / size_m.y());
  return o;
}

UvMapping UvFor(const ProceduralTextureOptions& options, const Eigen::Vector2d& offset_m) {
  UvMapping uv;
  uv.texture_size_m = Eigen::Vector2d(options.width_m(), options.height_m());
  uv.offset_m = offset_m;
  return uv;
}

SE3d WallPose(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d n = Eigen::Vector3d(normal.x(), normal.y(), 0.0).normalized();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R;
  R.col(0) = up.cross(n);
  R.col(1) = up;
  R.col(2) = n;
  return SE3d(SO3d::FromMatrix(R), centre);
}

SE3d FloorPose(const Eigen::Vector3d& centre, double yaw) { return Yawed(centre, yaw); }

SE3d CeilingPose(const Eigen::Vector3d& centre) {
  return SE3d(SO3d::RotX(std::numbers::pi), centre);
}

int AddBoxOnFloor(SceneBuilder* builder, const std::string& name, const Eigen::Vector3d& size_m,
                  int material, const UvMapping& uv, const Eigen::Vector3d& base, double yaw) {
  return builder->AddMesh(name, MakeBox(size_m, uv), material,
                          Yawed(base + Eigen::Vector3d(0, 0, size_m.z() / 2), yaw));
}

void AddTable(SceneBuilder* builder, const std::string& name, const Eigen::Vector2d& top_m,
              double height_m, int material, const UvMapping& uv, const Eigen::Vector3d& base,
              double yaw) {
  Mesh table;
  const double top_thickness = 0.04;
  const double leg = 0.05;
  AppendBox({top_m.x(), top_m.y(), top_thickness}, {0, 0, height_m - top_thickness / 2}, uv,
            &table);
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      AppendBox({leg, leg, height_m - top_thickness},
                {sx * (top_m.x() / 2 - 2 * leg), sy * (top_m.y() / 2 - 2 * leg),
                 (height_m - top_thickness) / 2},
                uv, &table);
    }
  }
  builder->AddMesh(name, std::move(table), material, Yawed(base, yaw));
}

void AddChair(SceneBuilder* builder, const std::string& name, int material, const UvMapping& uv,
              const Eigen::Vector3d& base, double yaw) {
  Mesh chair;
  const double seat = 0.45;
  const double leg = 0.04;
  AppendBox({seat, seat, 0.04}, {0, 0, 0.46}, uv, &chair);
  AppendBox({0.04, seat, 0.45}, {-seat / 2 + 0.02, 0, 0.46 + 0.245}, uv, &chair);
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      AppendBox({leg, leg, 0.44}, {sx * (seat / 2 - leg), sy * (seat / 2 - leg), 0.22}, uv, &chair);
    }
  }
  builder->AddMesh(name, std::move(chair), material, Yawed(base, yaw));
}

void AddShelf(SceneBuilder* builder, const std::string& name, const Eigen::Vector3d& size_m,
              int levels, int board_material, const std::vector<int>& book_materials,
              const UvMapping& uv, const Eigen::Vector3d& base, double yaw, Rng& rng) {
  MAVIS_CHECK(levels >= 2 && !book_materials.empty());
  const double board = 0.025;
  Mesh frame;
  for (int s : {-1, 1}) {
    AppendBox({board, size_m.y(), size_m.z()}, {s * (size_m.x() - board) / 2, 0, size_m.z() / 2},
              uv, &frame);
  }
  AppendBox({size_m.x(), 0.01, size_m.z()}, {0, size_m.y() / 2 - 0.005, size_m.z() / 2}, uv,
            &frame);  // back panel
  const double spacing = (size_m.z() - board) / (levels - 1);
  for (int k = 0; k < levels; ++k) {
    AppendBox({size_m.x() - 2 * board, size_m.y(), board}, {0, 0, board / 2 + k * spacing}, uv,
              &frame);
  }
  const SE3d T_world_shelf = Yawed(base, yaw);
  builder->AddMesh(name, std::move(frame), board_material, T_world_shelf);
  // Books stand on every board but the top one; each gets its own colour and height.
  int book = 0;
  for (int k = 0; k + 1 < levels; ++k) {
    double x = -size_m.x() / 2 + board + 0.01;
    const double z0 = board + k * spacing;  // top of board k
    while (true) {
      const double thickness = rng.Uniform(0.02, 0.07);
      if (x + thickness > size_m.x() / 2 - board - 0.01) break;
      if (rng.Uniform() < 0.12) {  // gaps keep the rows from looking regular
        x += rng.Uniform(0.03, 0.15);
        continue;
      }
      const double height = std::min(spacing - board - 0.02, rng.Uniform(0.16, 0.30));
      const double depth = size_m.y() * rng.Uniform(0.6, 0.9);
      const Eigen::Vector3d centre(x + thickness / 2, -size_m.y() / 2 + depth / 2 + 0.01,
                                   z0 + height / 2);
      const int material =
          book_materials[rng.UniformInt(0, static_cast<int>(book_materials.size()) - 1)];
      UvMapping book_uv = uv;
      book_uv.offset_m = Eigen::Vector2d(rng.Uniform(0, 5), rng.Uniform(0, 5));
      builder->AddMesh(name + "/book" + std::to_string(book++),
                       MakeBox({thickness, depth, height}, book_uv), material,
                       T_world_shelf * SE3d(SO3d(), centre));
      x += thickness + 0.002;
    }
  }
}

void AddPoster(SceneBuilder* builder, const std::string& name, const Eigen::Vector2d& size_m,
               const Eigen::Vector3d& centre, const Eigen::Vector3d& wall_normal,
               double texels_per_metre, std::uint64_t seed) {
  const ProceduralTextureOptions o =
      TextureFor(TextureKind::kPoster, size_m, texels_per_metre, seed);
  const int material = builder->AddTexturedMaterial(name, o);
  const Eigen::Vector3d n = wall_normal.normalized();
  builder->AddMesh(name, MakeQuad(size_m, UvFor(o)), material, WallPose(centre + 0.01 * n, n));
}

}  // namespace mavis::sim::internal
