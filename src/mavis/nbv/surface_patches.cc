#include "mavis/nbv/surface_patches.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <tuple>

#include "mavis/base/errors.h"

namespace mavis::nbv {
namespace {

// The axis direction (0..5: +x -x +y -y +z -z) nearest a unit normal.
int DominantDirection(const Eigen::Vector3d& n) {
  int axis = 0;
  n.cwiseAbs().maxCoeff(&axis);
  return 2 * axis + (n[axis] < 0.0 ? 1 : 0);
}

struct PatchAccumulator {
  std::vector<int> faces;
  Eigen::Vector3d weighted_centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d weighted_normal = Eigen::Vector3d::Zero();
  std::set<int> views;
};

}  // namespace

void SurfacePatchOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(patch_size_m, 0.0);
  if ((region_max.array() < region_min.array()).any()) {
    throw InvalidOptions("invalid option: region_max must not be below region_min");
  }
}

std::vector<SurfacePatch> BuildSurfacePatches(const CoverageResult& coverage,
                                              const std::vector<CameraView>& views,
                                              const SurfacePatchOptions& options) {
  options.Check();
  const FaceGeometry& g = coverage.geometry;
  // Ordered map: patches come out in the same order on every run.
  std::map<std::tuple<int, int, int, int>, PatchAccumulator> cells;
  for (std::size_t f = 0; f < g.size(); ++f) {
    const Eigen::Vector3d& c = g.centroids[f];
    if (g.areas_m2[f] <= 0.0) continue;
    if ((c.array() < options.region_min.array()).any() ||
        (c.array() > options.region_max.array()).any()) {
      continue;
    }
    const auto key = std::make_tuple(static_cast<int>(std::floor(c.x() / options.patch_size_m)),
                                     static_cast<int>(std::floor(c.y() / options.patch_size_m)),
                                     static_cast<int>(std::floor(c.z() / options.patch_size_m)),
                                     DominantDirection(g.normals[f]));
    PatchAccumulator& acc = cells[key];
    acc.faces.push_back(static_cast<int>(f));
    acc.weighted_centroid += g.areas_m2[f] * c;
    acc.weighted_normal += g.areas_m2[f] * g.normals[f];
    acc.views.insert(coverage.face_views[f].begin(), coverage.face_views[f].end());
  }
  std::vector<SurfacePatch> patches;
  patches.reserve(cells.size());
  for (const auto& [key, acc] : cells) {
    SurfacePatch patch;
    for (const int f : acc.faces) {
      const double area = g.areas_m2[f];
      patch.area_m2 += area;
      switch (coverage.faces[f].state) {
        case FaceState::kReconstructed:
          patch.reconstructed_area_m2 += area;
          break;
        case FaceState::kWeak:
          patch.weak_area_m2 += area;
          break;
        case FaceState::kUnseen:
          patch.unseen_area_m2 += area;
          break;
      }
    }
    if (acc.weighted_normal.norm() <= 0.0) continue;
    patch.normal_world = acc.weighted_normal.normalized();
    const Eigen::Vector3d centre = acc.weighted_centroid / patch.area_m2;
    // A face centroid lies on the surface; the mean of a curved patch may not, and a ray
    // aimed at a point inside the model would be blocked by the patch itself.
    int nearest = acc.faces.front();
    for (const int f : acc.faces) {
      if ((g.centroids[f] - centre).squaredNorm() < (g.centroids[nearest] - centre).squaredNorm()) {
        nearest = f;
      }
    }
    patch.point_world = g.centroids[nearest];
    for (const int v : acc.views) {
      MAVIS_CHECK(v >= 0 && v < static_cast<int>(views.size()), "view {} of {}", v, views.size());
      patch.view_centers_world.push_back(views[v].center_world());
    }
    patches.push_back(std::move(patch));
  }
  return patches;
}

}  // namespace mavis::nbv
