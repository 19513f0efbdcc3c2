#include "mavis/nbv/nbv_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/nbv/height_map.h"
#include "mavis/nbv/mesh_ray_caster.h"
#include "mavis/nbv/surface_patches.h"
#include "mavis/nbv/tour.h"

namespace mavis::nbv {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

void NbvPlannerOptions::Check() const {
  if ((region_max.array() < region_min.array()).any()) {
    throw InvalidOptions("invalid option: region_max must not be below region_min");
  }
  MAVIS_CHECK_OPTION_GE(candidate_margin_m, 0.0);
  MAVIS_CHECK_OPTION_GE(min_clearance_m, 0.0);
  MAVIS_CHECK_OPTION_GE(top_plane_above_m, 0.0);
  MAVIS_CHECK_OPTION_GT(plane_spacing_m, 0.0);
  MAVIS_CHECK_OPTION_GE(max_planes, 1);
  MAVIS_CHECK_OPTION_GT(height_map_cell_m, 0.0);
  MAVIS_CHECK_OPTION_GE(max_views, 0);
  MAVIS_CHECK_OPTION_GT(patch_size_m, 0.0);
  MAVIS_CHECK_OPTION_GE(num_threads, 0);
  for (std::size_t i = 0; i < plane_heights_m.size(); ++i) {
    if (!std::isfinite(plane_heights_m[i]) || plane_heights_m[i] < ground_z_m + min_clearance_m) {
      throw InvalidOptions(fmt::format(
          "invalid option: plane_heights_m[{}] = {} m is below the ground (ground_z_m {} + "
          "min_clearance_m {})",
          i, plane_heights_m[i], ground_z_m, min_clearance_m));
    }
  }
  candidates.Check();
  visibility.Check();
  selection.Check();
}

const char* PlanStatusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kEmptyModel:
      return "empty model";
    case PlanStatus::kNoCandidates:
      return "no candidate view";
    case PlanStatus::kNoGain:
      return "no gain";
  }
  return "?";
}

NbvPlan PlanNextBestViews(const TriangleMesh& model, const CoverageResult& coverage,
                          const std::vector<CameraView>& views, const CameraView& camera,
                          const Eigen::Vector3d& start_world, const NbvPlannerOptions& options) {
  options.Check();
  camera.Check();
  const auto start_time = Clock::now();
  NbvPlan plan;
  plan.path_world.push_back(start_world);
  if (model.triangles.empty()) {
    plan.status = PlanStatus::kEmptyModel;
    plan.message = "the model has no faces: nothing to plan against (did the reconstruction fail?)";
    return plan;
  }
  if (coverage.faces.size() != model.triangles.size()) {
    throw InputError("coverage", 0,
                     fmt::format("coverage of {} faces given for a model of {} faces",
                                 coverage.faces.size(), model.triangles.size()));
  }

  // 1. Patches of the region of interest.
  auto t = Clock::now();
  std::vector<SurfacePatch> patches =
      BuildSurfacePatches(coverage, views,
                          SurfacePatchOptions{.patch_size_m = options.patch_size_m,
                                              .region_min = options.region_min,
                                              .region_max = options.region_max});
  plan.num_patches = static_cast<int>(patches.size());
  for (const SurfacePatch& p : patches) plan.deficient_area_m2 += p.deficient_area_m2();
  // The highest vertex of a face of the region.
  double region_top = -std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < model.triangles.size(); ++f) {
    const Eigen::Vector3d& c = coverage.geometry.centroids[f];
    if ((c.array() < options.region_min.array()).any() ||
        (c.array() > options.region_max.array()).any()) {
      continue;
    }
    for (int k = 0; k < 3; ++k)
      region_top = std::max(region_top, model.vertices[model.triangles[f][k]].z());
  }
  plan.timings.patches_s = SecondsSince(t);
  if (patches.empty()) {
    plan.status = PlanStatus::kEmptyModel;
    plan.message = "no face of the model lies in the region of interest";
    plan.timings.total_s = SecondsSince(start_time);
    return plan;
  }

  // 2. Planes, high to low, the top one clearing the highest point of the region.
  const HeightMap height_map(model, options.height_map_cell_m, options.ground_z_m);
  const double lowest = options.ground_z_m + options.min_clearance_m;
  if (!options.plane_heights_m.empty()) {
    plan.plane_heights_m = options.plane_heights_m;
    std::sort(plan.plane_heights_m.rbegin(), plan.plane_heights_m.rend());
  } else {
    const double top =
        region_top + std::max(options.top_plane_above_m, options.candidates.safety_margin_m);
    for (int k = 0; k < options.max_planes; ++k) {
      const double z = std::max(top, lowest) - k * options.plane_spacing_m;
      if (z < lowest) break;
      plan.plane_heights_m.push_back(z);
    }
  }
  const SafeTravelOptions travel{
      .clearance_m = options.candidates.safety_margin_m,
      .radius_m = options.candidates.safety_radius_m,
      .cruise_z_m = std::max(height_map.max_height_m() + options.candidates.safety_margin_m,
                             plan.plane_heights_m.front())};
  const Eigen::Vector2d xy_min =
      options.region_min.head<2>() - Eigen::Vector2d::Constant(options.candidate_margin_m);
  const Eigen::Vector2d xy_max =
      options.region_max.head<2>() + Eigen::Vector2d::Constant(options.candidate_margin_m);
  // Keep the candidate grid finite when the region is unbounded: the model's extent.
  Eigen::Vector2d model_lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d model_hi = -model_lo;
  for (const SurfacePatch& p : patches) {
    model_lo = model_lo.cwiseMin(p.point_world.head<2>());
    model_hi = model_hi.cwiseMax(p.point_world.head<2>());
  }
  const Eigen::Vector2d grid_min =
      xy_min.cwiseMax(model_lo - Eigen::Vector2d::Constant(options.candidate_margin_m));
  const Eigen::Vector2d grid_max =
      xy_max.cwiseMin(model_hi + Eigen::Vector2d::Constant(options.candidate_margin_m));

  const MeshRayCaster caster(model);
  Eigen::Vector3d at = start_world;
  int budget = options.max_views;
  std::string last_reason;
  for (std::size_t plane = 0; plane < plan.plane_heights_m.size() && budget > 0; ++plane) {
    const double z = plan.plane_heights_m[plane];
    t = Clock::now();
    const std::vector<CandidateView> candidates =
        GenerateCandidateViews(z, static_cast<int>(plane), grid_min, grid_max, patches, height_map,
                               camera, options.candidates);
    plan.timings.candidates_s += SecondsSince(t);
    plan.num_candidates += static_cast<int>(candidates.size());
    if (candidates.empty()) continue;
    std::vector<CameraView> candidate_views;
    candidate_views.reserve(candidates.size());
    for (const CandidateView& c : candidates)
      candidate_views.push_back(WithPose(camera, c.T_world_cam));
    t = Clock::now();
    const std::vector<std::vector<VisiblePatch>> visibility = ComputePatchVisibility(
        candidate_views, patches, caster, options.visibility, options.num_threads);
    plan.timings.visibility_s += SecondsSince(t);

    t = Clock::now();
    ViewSelectionOptions selection = options.selection;
    selection.max_views = budget;
    const ViewSelectionResult chosen =
        SelectViewsGreedy(candidate_views, visibility, selection, &patches);
    plan.timings.selection_s += SecondsSince(t);
    last_reason = chosen.stop_reason;
    if (chosen.selected.empty()) continue;
    budget -= static_cast<int>(chosen.selected.size());
    plan.expected_gain_m2 += chosen.total_gain_m2;

    // 4. Tour of this plane from where the flight is.
    t = Clock::now();
    std::vector<Eigen::Vector3d> positions;
    for (const SelectedView& s : chosen.selected) {
      positions.push_back(candidate_views[s.candidate].center_world());
    }
    const TravelCost safe = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return SafeTravelLength(a, b, height_map, travel);
    };
    for (const int i : OrderTour(at, positions, safe)) {
      const SelectedView& s = chosen.selected[i];
      const std::vector<Eigen::Vector3d> leg = SafeConnection(at, positions[i], height_map, travel);
      plan.path_world.insert(plan.path_world.end(), leg.begin(), leg.end());
      at = positions[i];
      plan.views.push_back(PlannedView{.T_world_cam = candidate_views[s.candidate].T_world_cam,
                                       .plane_index = static_cast<int>(plane),
                                       .plane_z_m = z,
                                       .gain_m2 = s.gain_m2,
                                       .overlap = s.overlap});
    }
    plan.timings.tour_s += SecondsSince(t);
  }
  plan.path_length_m = PathLength(plan.path_world);
  plan.timings.total_s = SecondsSince(start_time);
  if (plan.num_candidates == 0) {
    plan.status = PlanStatus::kNoCandidates;
    plan.message = fmt::format(
        "no candidate view on {} plane(s) between {:.2f} and {:.2f} m: none keeps {} m above "
        "the model or none sees weak or unseen surface",
        plan.plane_heights_m.size(), plan.plane_heights_m.back(), plan.plane_heights_m.front(),
        options.candidates.safety_margin_m);
  } else if (plan.views.empty()) {
    plan.status = PlanStatus::kNoGain;
    plan.message =
        fmt::format("{} candidates, none selected: {}", plan.num_candidates, last_reason);
  } else {
    plan.message = last_reason;
  }
  return plan;
}

}  // namespace mavis::nbv
