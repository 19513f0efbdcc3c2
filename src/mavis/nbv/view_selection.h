#pragma once

// Greedy next-best-view selection (a set cover, as in the thesis): repeatedly take the candidate
// with the largest gain among those that overlap enough with what is already covered, update
// the patches it sees, stop when the gain runs out or the budget is spent.
//
// Two gain criteria:
//   kReconstructability (default): the MVS-aware measure. A patch's state u in [0, 1] is
//     0.5 min(1, n / target_views) + 0.5 min(1, theta / target_triangulation_angle_deg), with n
//     its views and theta their largest triangulation angle; the gain of a view is the
//     patch's deficient (weak + unseen) area times the rise of u it brings, summed over the
//     patches it sees. A deficient patch whose views already give u = 1 (weak for its MVS
//     confidence, or on the rim of a hole) counts as seen once, so that new views, from new
//     directions, can still raise it.
//   kGeometry: the thesis' geometry-only criterion: the area of patches no view sees yet,
//     weighted by the cosine of the viewing angle; once seen a patch gives nothing more.
// Overlap: a candidate qualifies only when at least min_overlap of the area it sees has been
// seen by an existing or a previously selected view, so that structure from motion can
// register it (with known poses this keeps the MVS neighbour search fed as well).

#include <string>
#include <vector>

#include "mavis/nbv/candidate_views.h"
#include "mavis/nbv/surface_patches.h"

namespace mavis::nbv {

enum class SelectionCriterion { kReconstructability, kGeometry };
const char* SelectionCriterionName(SelectionCriterion criterion);
// "reconstructability" or "geometry"; throws InvalidOptions otherwise.
SelectionCriterion ParseSelectionCriterion(const std::string& name);

struct ViewSelectionOptions {
  SelectionCriterion criterion = SelectionCriterion::kReconstructability;
  int max_views = 10;         // budget of this call
  double min_gain_m2 = 0.25;  // stop when the best candidate gains less
  double min_overlap = 0.3;   // fraction of a candidate's visible area already seen
  int target_views = 3;       // as CoverageOptions::min_views_reconstructed
  double target_triangulation_angle_deg = 10.0;
  void Check() const;
};

struct SelectedView {
  int candidate = 0;     // index into the candidates
  double gain_m2 = 0.0;  // at the time it was chosen
  double overlap = 0.0;  // fraction of its visible area seen before it
};

struct ViewSelectionResult {
  std::vector<SelectedView> selected;  // in the order chosen
  double total_gain_m2 = 0.0;
  std::string stop_reason;  // "budget", "gain below min_gain_m2", "no candidate overlaps", ...
};

// visibility[c]: the patches candidate c sees (ComputePatchVisibility). `patches` is updated:
// each selected view's centre joins the view centres of the patches it sees, so a second call
// (the next plane) continues where this one stopped.
ViewSelectionResult SelectViewsGreedy(const std::vector<CameraView>& candidates,
                                      const std::vector<std::vector<VisiblePatch>>& visibility,
                                      const ViewSelectionOptions& options,
                                      std::vector<SurfacePatch>* patches);

// u of a patch at `point` seen from `centers` plus `extra_views` views of unknown direction.
double PatchState(const Eigen::Vector3d& point, const std::vector<Eigen::Vector3d>& centers,
                  int extra_views, const ViewSelectionOptions& options);

}  // namespace mavis::nbv
