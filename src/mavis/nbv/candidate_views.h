#pragma once

// Candidate views of the next-best-view search (thesis section 6): positions on a grid in a
// horizontal plane above the reconstructed geometry, each with a few headings, the camera
// pitched down toward the weak or unseen surface in that heading's field of view. A position is
// kept only when the model within safety_radius_m below it stays safety_margin_m under the
// plane, so flying in the plane cannot hit what has been reconstructed.

#include <vector>

#include <Eigen/Core>

#include "mavis/nbv/camera_view.h"
#include "mavis/nbv/height_map.h"
#include "mavis/nbv/mesh_ray_caster.h"
#include "mavis/nbv/surface_patches.h"

namespace mavis::nbv {

struct CandidateViewOptions {
  double grid_spacing_m = 1.5;   // positions in the plane
  int num_headings = 8;          // yaw directions per position
  double min_pitch_deg = 15.0;   // below the horizon; 90 looks straight down
  double look_range_m = 15.0;    // deficient patches farther away do not steer the pitch
  double safety_margin_m = 1.5;  // vertical clearance above the model
  double safety_radius_m = 1.0;  // horizontal extent of that clearance
  void Check() const;
};

struct CandidateView {
  SE3d T_world_cam;
  int plane_index = 0;
};

// Candidates at height plane_z_m over the x-y box [xy_min, xy_max]. `camera` supplies the
// intrinsics (its pose is ignored) and the field of view that decides which patches steer each
// heading's pitch. Headings that see no deficient patch are skipped.
std::vector<CandidateView> GenerateCandidateViews(
    double plane_z_m, int plane_index, const Eigen::Vector2d& xy_min, const Eigen::Vector2d& xy_max,
    const std::vector<SurfacePatch>& patches, const HeightMap& height_map, const CameraView& camera,
    const CandidateViewOptions& options);

// What a view sees, as coverage.h defines seeing (distance, angle to the normal, inside the
// image, unoccluded by the model).
struct PatchVisibilityOptions {
  double max_view_angle_deg = 60.0;
  double min_distance_m = 0.2;
  double max_distance_m = 30.0;
  double image_margin_px = 10.0;
  double ray_end_tolerance_m = 0.05;
  void Check() const;
};

struct VisiblePatch {
  int patch = 0;
  double cos_view_angle = 1.0;  // between the patch normal and the direction to the camera
};

// For every view, the patches it sees, ascending. Runs on num_threads threads (0: all).
std::vector<std::vector<VisiblePatch>> ComputePatchVisibility(
    const std::vector<CameraView>& views, const std::vector<SurfacePatch>& patches,
    const MeshRayCaster& caster, const PatchVisibilityOptions& options, int num_threads);

}  // namespace mavis::nbv
