#include "mavis/nbv/view_selection.h"

#include <algorithm>
#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::nbv {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

// What the selection tracks per patch: the views that count for its state and their largest
// triangulation angle.
struct TrackedPatch {
  std::vector<Eigen::Vector3d> rays;  // unit, patch -> view centre
  int extra_views = 0;
  double max_angle_deg = 0.0;
  bool seen = false;  // by any view, for the overlap and the geometry criterion
  double state = 0.0;
};

double StateOf(int num_views, double angle_deg, const ViewSelectionOptions& options) {
  return 0.5 * std::min(1.0, static_cast<double>(num_views) / options.target_views) +
         0.5 * std::min(1.0, angle_deg / options.target_triangulation_angle_deg);
}

double MaxAngleWith(const std::vector<Eigen::Vector3d>& rays, const Eigen::Vector3d& ray,
                    double current_deg) {
  double min_cos = std::cos(current_deg / kDegPerRad);
  for (const Eigen::Vector3d& r : rays) min_cos = std::min(min_cos, r.dot(ray));
  return std::acos(std::clamp(min_cos, -1.0, 1.0)) * kDegPerRad;
}

}  // namespace

const char* SelectionCriterionName(SelectionCriterion criterion) {
  return criterion == SelectionCriterion::kGeometry ? "geometry" : "reconstructability";
}

SelectionCriterion ParseSelectionCriterion(const std::string& name) {
  if (name == "reconstructability") return SelectionCriterion::kReconstructability;
  if (name == "geometry") return SelectionCriterion::kGeometry;
  throw InvalidOptions("invalid option: selection criterion '" + name +
                       "', must be 'reconstructability' or 'geometry'");
}

void ViewSelectionOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(max_views, 0);
  MAVIS_CHECK_OPTION_GE(min_gain_m2, 0.0);
  MAVIS_CHECK_OPTION_GE(min_overlap, 0.0);
  MAVIS_CHECK_OPTION_LE(min_overlap, 1.0);
  MAVIS_CHECK_OPTION_GE(target_views, 1);
  MAVIS_CHECK_OPTION_GT(target_triangulation_angle_deg, 0.0);
}

double PatchState(const Eigen::Vector3d& point, const std::vector<Eigen::Vector3d>& centers,
                  int extra_views, const ViewSelectionOptions& options) {
  std::vector<Eigen::Vector3d> rays;
  double angle = 0.0;
  for (const Eigen::Vector3d& c : centers) {
    const Eigen::Vector3d ray = (c - point).normalized();
    angle = MaxAngleWith(rays, ray, angle);
    rays.push_back(ray);
  }
  return StateOf(static_cast<int>(rays.size()) + extra_views, angle, options);
}

ViewSelectionResult SelectViewsGreedy(const std::vector<CameraView>& candidates,
                                      const std::vector<std::vector<VisiblePatch>>& visibility,
                                      const ViewSelectionOptions& options,
                                      std::vector<SurfacePatch>* patches) {
  options.Check();
  MAVIS_CHECK(patches != nullptr);
  MAVIS_CHECK(visibility.size() == candidates.size(), "{} visibility lists for {} candidates",
              visibility.size(), candidates.size());
  const std::size_t num_patches = patches->size();
  std::vector<TrackedPatch> state(num_patches);
  for (std::size_t p = 0; p < num_patches; ++p) {
    const SurfacePatch& patch = (*patches)[p];
    TrackedPatch& s = state[p];
    s.seen = !patch.view_centers_world.empty();
    for (const Eigen::Vector3d& c : patch.view_centers_world) {
      const Eigen::Vector3d ray = (c - patch.point_world).normalized();
      s.max_angle_deg = MaxAngleWith(s.rays, ray, s.max_angle_deg);
      s.rays.push_back(ray);
    }
    s.state = StateOf(static_cast<int>(s.rays.size()), s.max_angle_deg, options);
    if (patch.deficient_area_m2() > 0.0 && s.state >= 1.0) {
      s.rays.clear();
      s.extra_views = 1;
      s.max_angle_deg = 0.0;
      s.state = StateOf(1, 0.0, options);
    }
  }

  ViewSelectionResult result;
  std::vector<bool> taken(candidates.size(), false);
  while (static_cast<int>(result.selected.size()) < options.max_views) {
    int best = -1;
    double best_gain = 0.0;
    double best_overlap = 0.0;
    bool any_gain_without_overlap = false;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (taken[c] || visibility[c].empty()) continue;
      const Eigen::Vector3d center = candidates[c].center_world();
      double gain = 0.0;
      double seen_area = 0.0;
      double visible_area = 0.0;
      for (const VisiblePatch& vp : visibility[c]) {
        const SurfacePatch& patch = (*patches)[vp.patch];
        const TrackedPatch& s = state[vp.patch];
        visible_area += patch.area_m2;
        if (s.seen) seen_area += patch.area_m2;
        if (options.criterion == SelectionCriterion::kGeometry) {
          if (!s.seen) gain += patch.area_m2 * vp.cos_view_angle;
          continue;
        }
        if (patch.deficient_area_m2() <= 0.0 || s.state >= 1.0) continue;
        const Eigen::Vector3d ray = (center - patch.point_world).normalized();
        const double angle = MaxAngleWith(s.rays, ray, s.max_angle_deg);
        const double next =
            StateOf(static_cast<int>(s.rays.size()) + s.extra_views + 1, angle, options);
        gain += patch.deficient_area_m2() * (next - s.state);
      }
      if (visible_area <= 0.0) continue;
      const double overlap = seen_area / visible_area;
      if (overlap < options.min_overlap) {
        if (gain >= options.min_gain_m2) any_gain_without_overlap = true;
        continue;
      }
      // Ties go to the lower index: the same inputs give the same plan.
      if (gain > best_gain) {
        best = static_cast<int>(c);
        best_gain = gain;
        best_overlap = overlap;
      }
    }
    if (best < 0 || best_gain < options.min_gain_m2) {
      result.stop_reason = best < 0 && any_gain_without_overlap
                               ? "no candidate with gain overlaps enough with the covered surface"
                               : "gain below min_gain_m2";
      break;
    }
    taken[best] = true;
    result.selected.push_back(
        SelectedView{.candidate = best, .gain_m2 = best_gain, .overlap = best_overlap});
    result.total_gain_m2 += best_gain;
    const Eigen::Vector3d center = candidates[best].center_world();
    for (const VisiblePatch& vp : visibility[best]) {
      SurfacePatch& patch = (*patches)[vp.patch];
      TrackedPatch& s = state[vp.patch];
      const Eigen::Vector3d ray = (center - patch.point_world).normalized();
      s.max_angle_deg = MaxAngleWith(s.rays, ray, s.max_angle_deg);
      s.rays.push_back(ray);
      s.seen = true;
      s.state = StateOf(static_cast<int>(s.rays.size()) + s.extra_views, s.max_angle_deg, options);
      patch.view_centers_world.push_back(center);
    }
  }
  if (result.stop_reason.empty()) result.stop_reason = "budget";
  return result;
}

}  // namespace mavis::nbv
