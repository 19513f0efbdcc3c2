#pragma once

// SurfacePatch: the unit of next-best-view planning. Planning against every face of a Poisson
// mesh (10^5 faces) times every candidate view would cost seconds per iteration; faces are
// instead pooled by voxel and by dominant normal direction into patches of about patch_size_m,
// each remembering how much of its area is reconstructed, weak and unseen and from where it
// has been seen. Opposite sides of a thin wall fall into different patches (their normals point
// to different axes), so seeing one side never counts for the other.

#include <vector>

#include <Eigen/Core>

#include "mavis/nbv/camera_view.h"
#include "mavis/nbv/coverage.h"

namespace mavis::nbv {

struct SurfacePatch {
  Eigen::Vector3d point_world;   // centroid of the patch face nearest its area-weighted centre
  Eigen::Vector3d normal_world;  // area-weighted mean normal, unit
  double area_m2 = 0.0;
  double reconstructed_area_m2 = 0.0;
  double weak_area_m2 = 0.0;
  double unseen_area_m2 = 0.0;
  // Centres of the views that see any of its faces (existing views first, then views
  // selected by the planner).
  std::vector<Eigen::Vector3d> view_centers_world;
  double deficient_area_m2() const { return weak_area_m2 + unseen_area_m2; }
};

struct SurfacePatchOptions {
  double patch_size_m = 0.5;
  // Only faces whose centroid lies in this box become patches (the region of interest).
  Eigen::Vector3d region_min = Eigen::Vector3d::Constant(-1e9);
  Eigen::Vector3d region_max = Eigen::Vector3d::Constant(1e9);
  void Check() const;
};

// `views` are those the coverage was evaluated with (coverage.face_views index them).
std::vector<SurfacePatch> BuildSurfacePatches(const CoverageResult& coverage,
                                              const std::vector<CameraView>& views,
                                              const SurfacePatchOptions& options);

}  // namespace mavis::nbv
