#pragma once

// Plane-by-plane next-best-view planning (thesis section 6): given the current model, its
// coverage and the views taken so far, choose the next views and the flight through them.
//
//  1. Faces of the region of interest are pooled into patches (surface_patches.h).
//  2. Flight planes, highest first: the top one top_plane_above_m (at least safety_margin_m)
//     above the highest model point in the region, so that its views take in wide swaths of
//     roof-like surface, each next one plane_spacing_m lower, down to min_clearance_m above the
//     ground (or the explicit plane_heights_m). On each plane, candidates on a grid
//     (candidate_views.h) where the model stays safety_margin_m below.
//  3. Greedy selection (view_selection.h) on the highest plane until its gain runs out, then on
//     the next lower one, within the budget of max_views.
//  4. The chosen views of each plane are toured (nearest neighbour + 2-opt) from where the
//     flight enters the plane; legs that would pass too close to the model climb to the cruise
//     altitude above everything (tour.h).
// The result says why nothing was planned (empty model, no candidate, no gain) instead of
// throwing: in an active loop these are outcomes, not errors.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/triangle_mesh.h"
#include "mavis/nbv/candidate_views.h"
#include "mavis/nbv/coverage.h"
#include "mavis/nbv/view_selection.h"

namespace mavis::nbv {

struct NbvPlannerOptions {
  // Region of interest: the surface to complete (faces with centroid inside) and, grown by
  // candidate_margin_m in x-y, where candidates may be.
  Eigen::Vector3d region_min = Eigen::Vector3d::Constant(-1e9);
  Eigen::Vector3d region_max = Eigen::Vector3d::Constant(1e9);
  double candidate_margin_m = 4.0;
  double ground_z_m = 0.0;
  double min_clearance_m = 1.0;  // no plane lower than this above the ground
  double top_plane_above_m = 4.0;
  double plane_spacing_m = 1.5;
  int max_planes = 5;
  std::vector<double> plane_heights_m;  // explicit planes (any order); empty: automatic
  double height_map_cell_m = 0.25;
  int max_views = 10;
  double patch_size_m = 0.5;
  CandidateViewOptions candidates;
  PatchVisibilityOptions visibility;
  ViewSelectionOptions selection;  // its max_views is replaced by the remaining budget
  int num_threads = 2;
  void Check() const;  // InvalidOptions, e.g. for a plane below the ground
};

enum class PlanStatus { kOk, kEmptyModel, kNoCandidates, kNoGain };
const char* PlanStatusName(PlanStatus status);

struct PlannedView {
  SE3d T_world_cam;
  int plane_index = 0;
  double plane_z_m = 0.0;
  double gain_m2 = 0.0;
  double overlap = 0.0;
};

struct PlanTimings {
  double patches_s = 0.0;
  double candidates_s = 0.0;
  double visibility_s = 0.0;
  double selection_s = 0.0;
  double tour_s = 0.0;
  double total_s = 0.0;
};

struct NbvPlan {
  PlanStatus status = PlanStatus::kOk;
  std::string message;                      // why, when not kOk; the stop reason otherwise
  std::vector<PlannedView> views;           // in flight order
  std::vector<Eigen::Vector3d> path_world;  // start, then every waypoint; views are waypoints
  double path_length_m = 0.0;
  std::vector<double> plane_heights_m;  // high to low, those searched
  int num_patches = 0;
  int num_candidates = 0;
  double deficient_area_m2 = 0.0;  // in the region, before the plan
  double expected_gain_m2 = 0.0;
  PlanTimings timings;
};

// model: the current surface; coverage: EvaluateCoverage(model, views, ...); views: those the
// coverage was evaluated with; camera: intrinsics of the new views; start_world: where the
// vehicle is. Throws InputError when coverage does not belong to the model, InvalidOptions for
// bad options.
NbvPlan PlanNextBestViews(const TriangleMesh& model, const CoverageResult& coverage,
                          const std::vector<CameraView>& views, const CameraView& camera,
                          const Eigen::Vector3d& start_world, const NbvPlannerOptions& options);

}  // namespace mavis::nbv
