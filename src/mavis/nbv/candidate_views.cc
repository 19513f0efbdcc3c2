#include "mavis/nbv/candidate_views.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "mavis/base/errors.h"

namespace mavis::nbv {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;

double WrapAngle(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a < -kPi) a += 2.0 * kPi;
  return a;
}

}  // namespace

void CandidateViewOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(grid_spacing_m, 0.0);
  MAVIS_CHECK_OPTION_GE(num_headings, 1);
  MAVIS_CHECK_OPTION_GE(min_pitch_deg, 0.0);
  MAVIS_CHECK_OPTION_LE(min_pitch_deg, 90.0);
  MAVIS_CHECK_OPTION_GT(look_range_m, 0.0);
  MAVIS_CHECK_OPTION_GE(safety_margin_m, 0.0);
  MAVIS_CHECK_OPTION_GE(safety_radius_m, 0.0);
}

void PatchVisibilityOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(max_view_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_LE(max_view_angle_deg, 90.0);
  MAVIS_CHECK_OPTION_GE(min_distance_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_distance_m, min_distance_m);
  MAVIS_CHECK_OPTION_GE(ray_end_tolerance_m, 0.0);
}

std::vector<CandidateView> GenerateCandidateViews(
    double plane_z_m, int plane_index, const Eigen::Vector2d& xy_min, const Eigen::Vector2d& xy_max,
    const std::vector<SurfacePatch>& patches, const HeightMap& height_map, const CameraView& camera,
    const CandidateViewOptions& options) {
  options.Check();
  camera.Check();
  const double half_hfov = std::atan2(0.5 * camera.width, camera.fx);
  std::vector<CandidateView> candidates;
  const int nx =
      static_cast<int>(std::floor((xy_max.x() - xy_min.x()) / options.grid_spacing_m)) + 1;
  const int ny =
      static_cast<int>(std::floor((xy_max.y() - xy_min.y()) / options.grid_spacing_m)) + 1;
  // The grid is centred in the box so that symmetric scenes get symmetric candidates.
  const Eigen::Vector2d offset =
      0.5 * (xy_max - xy_min - options.grid_spacing_m * Eigen::Vector2d(nx - 1, ny - 1));
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector2d xy = xy_min + offset + options.grid_spacing_m * Eigen::Vector2d(i, j);
      if (height_map.MaxHeightNear(xy.x(), xy.y(), options.safety_radius_m) +
              options.safety_margin_m >
          plane_z_m) {
        continue;
      }
      const Eigen::Vector3d position(xy.x(), xy.y(), plane_z_m);
      // Bearing and depression of every deficient patch that faces this position.
      std::vector<double> bearing, depression, weight;
      for (const SurfacePatch& patch : patches) {
        if (patch.deficient_area_m2() <= 0.0) continue;
        const Eigen::Vector3d to_position = position - patch.point_world;
        const double distance = to_position.norm();
        if (distance > options.look_range_m || distance < 1e-6) continue;
        if (patch.normal_world.dot(to_position) <= 0.0) continue;
        bearing.push_back(std::atan2(-to_position.y(), -to_position.x()));
        depression.push_back(std::atan2(to_position.z(), to_position.head<2>().norm()));
        weight.push_back(patch.deficient_area_m2());
      }
      if (weight.empty()) continue;
      for (int h = 0; h < options.num_headings; ++h) {
        const double yaw = 2.0 * kPi * h / options.num_headings;
        double sum_w = 0.0;
        double sum_depression = 0.0;
        for (std::size_t k = 0; k < weight.size(); ++k) {
          if (std::abs(WrapAngle(bearing[k] - yaw)) > half_hfov) continue;
          sum_w += weight[k];
          sum_depression += weight[k] * depression[k];
        }
        if (sum_w <= 0.0) continue;
        // Aim the optical axis at the area-weighted mean depression of what this heading would
        // see, no higher than min_pitch and no lower than straight down.
        const double pitch =
            std::clamp(sum_depression / sum_w, options.min_pitch_deg * kRadPerDeg, 0.5 * kPi);
        const Eigen::Vector3d forward(std::cos(pitch) * std::cos(yaw),
                                      std::cos(pitch) * std::sin(yaw), -std::sin(pitch));
        const Eigen::Vector3d right_hint(std::sin(yaw), -std::cos(yaw), 0.0);
        candidates.push_back(
            CandidateView{.T_world_cam = SE3d(LookAtRotation(forward, right_hint), position),
                          .plane_index = plane_index});
      }
    }
  }
  return candidates;
}

std::vector<std::vector<VisiblePatch>> ComputePatchVisibility(
    const std::vector<CameraView>& views, const std::vector<SurfacePatch>& patches,
    const MeshRayCaster& caster, const PatchVisibilityOptions& options, int num_threads) {
  options.Check();
  std::vector<std::vector<VisiblePatch>> visible(views.size());
  const double cos_max = std::cos(options.max_view_angle_deg * kRadPerDeg);
  auto run = [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      const Eigen::Vector3d center = views[v].center_world();
      for (std::size_t p = 0; p < patches.size(); ++p) {
        const Eigen::Vector3d to_camera = center - patches[p].point_world;
        const double distance = to_camera.norm();
        if (distance < options.min_distance_m || distance > options.max_distance_m) continue;
        const double cos_angle = patches[p].normal_world.dot(to_camera) / distance;
        if (cos_angle < cos_max) continue;
        if (!views[v].Project(patches[p].point_world, -options.image_margin_px)) continue;
        if (!caster.Visible(center, patches[p].point_world, options.ray_end_tolerance_m)) continue;
        visible[v].push_back(
            VisiblePatch{.patch = static_cast<int>(p), .cos_view_angle = cos_angle});
      }
    }
  };
  int threads =
      num_threads > 0 ? num_threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, std::max(1, static_cast<int>(views.size())));
  if (threads == 1) {
    run(0, views.size());
    return visible;
  }
  // Each thread fills its own block of slots: the result does not depend on the thread count.
  std::vector<std::thread> pool;
  const std::size_t chunk = (views.size() + threads - 1) / threads;
  for (int t = 0; t < threads; ++t) {
    const std::size_t begin = t * chunk;
    const std::size_t end = std::min(views.size(), begin + chunk);
    if (begin < end) pool.emplace_back(run, begin, end);
  }
  for (std::thread& thread : pool) thread.join();
  return visible;
}

}  // namespace mavis::nbv
