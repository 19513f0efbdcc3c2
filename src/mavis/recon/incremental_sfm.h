#pragma once

// Incremental structure from motion (Snavely et al. 2006; Schoenberger and Frahm 2016, COLMAP):
//  1. two-view initialisation on the verified pair with the most triangulated points among the
//     pairs with enough parallax (geometry/two_view_geometry.h, E or H);
//  2. next-best-view registration: the unregistered image that sees the most triangulated tracks,
//     by PnP RANSAC (geometry/pnp.h); when none sees enough of them, by 2D-3D matching of an
//     image's descriptors against the model's points, else from the relative pose to a
//     registered neighbour with the scale from the few model points the image sees;
//  3. triangulation of the tracks the new image completes, and continuation of the tracks it
//     extends (reprojection check);
//  4. local bundle adjustment (the new image and its most covisible images free, their other
//     observers fixed) after every registration, global bundle adjustment whenever the model has
//     grown by global_ba_growth, each followed by outlier filtering (reprojection error,
//     triangulation angle); retriangulation of the failed tracks after each global adjustment;
//  5. when images remain unregistered, a second model grown from the best pair among them,
//     merged into the first by a similarity (common images, seam pairs), then global bundle
//     adjustment and back to 2.
//
// Known-pose mode (RunKnownPoseSfm): images with a known T_cam_world (vehicle poses from SLAM or
// ground truth) start registered, all their tracks are triangulated, and every bundle adjustment
// keeps them near their priors (PosePrior); images without a pose are registered by PnP as above.
// The model is then in the frame and scale of the priors.
//
// Intrinsics are held fixed (calibrated cameras). Poses are T_cam_world; without priors the
// frame is the first image of the initial pair and the scale its unit baseline.

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mavis/geometry/se3.h"
#include "mavis/geometry/sparse_model.h"
#include "mavis/recon/sfm_problem.h"

namespace mavis::recon {

struct SfmOptions {
  // Initialisation.
  int init_min_inliers = 100;          // two-view inliers of the initial pair
  double init_min_parallax_deg = 4.0;  // median triangulation angle; relaxed to 1 if none has it
  int init_max_pairs_tried = 40;       // the pairs with the most matches first

  // Registration.
  int min_pnp_inliers = 20;
  double pnp_max_error_px = 4.0;
  int max_registration_attempts = 3;  // per image; retried after the model has grown
  // When no image sees min_pnp_inliers model points: register an image from the relative pose
  // to its best-matched registered neighbour, the baseline length fixed by the model points it
  // sees (at least this many must then reproject within pnp_max_error_px).
  bool two_view_registration = true;
  int min_two_view_scale_points = 4;
  // When no image sees min_pnp_inliers model points through its tracks (and the images carry
  // descriptors): match an image's descriptors against those of the model's points (nearest
  // point, ratio test against the second nearest point, distance bound), P3P RANSAC on these
  // with its tracks' correspondences (at least active_search_min_inliers), then the search by
  // projection below; the image registers when min_pnp_inliers agree. Unlike the two-view path
  // it needs no single well-matched neighbour: every registered view of a point votes.
  bool active_search = true;
  double active_search_max_ratio = 0.8;
  double active_search_max_distance = 0.7;
  // Low because the search by projection confirms the pose (dinoSR0006 has 9; docs/recon.md).
  int active_search_min_inliers = 8;
  // After a pose is found (any path): model points that project within projection_search_px of
  // a feature of the image whose descriptor is the nearest of those around and within
  // projection_search_max_distance (ratio projection_search_max_ratio to the second nearest)
  // join that feature's track when they reproject within pnp_max_error_px (the 2D-3D
  // registration above always runs the search, for its inlier count). Off: on the Middlebury
  // rings the extended tracks worsen the poses (templeSparseRing 0.30 -> 0.74 deg), the added
  // observations being largely silhouette features that move with the view (docs/recon.md).
  bool projection_search = false;
  double projection_search_px = 6.0;
  double projection_search_max_ratio = 0.9;
  double projection_search_max_distance = 0.8;
  // When images remain that neither path can register (links of the overlap graph too weak to
  // carry the scale): grow a second model from the best pair among them and merge it into the
  // first by the similarity its common images and seam pairs give (internal/model_merge.h),
  // up to this many times; 0 disables it. The rotations of the links must agree within
  // merge_max_rotation_spread_deg.
  int max_merged_models = 3;
  double merge_max_rotation_spread_deg = 5.0;

  // Triangulation and filtering.
  double max_reprojection_error_px = 4.0;
  double min_triangulation_angle_deg = 1.5;

  // Bundle adjustment.
  int local_ba_num_images = 6;     // most covisible images freed with the new one
  double global_ba_growth = 1.25;  // global BA when registered >= growth * at the last one
  double huber_px = 2.0;
  int local_ba_iterations = 25;
  int global_ba_iterations = 50;
  int num_threads = 2;

  // Known-pose mode: prior sigmas of PosePrior.
  double prior_sigma_position_m = 0.05;
  double prior_sigma_rotation_deg = 0.5;

  std::uint64_t seed = 1;

  void Check() const;  // throws InvalidOptions naming the field
};

struct SfmTimings {
  double initialization_s = 0.0;
  double registration_s = 0.0;
  double triangulation_s = 0.0;
  double bundle_adjustment_s = 0.0;
  double filtering_s = 0.0;
  double total_s = 0.0;
};

struct SfmReport {
  bool success = false;
  std::string message;  // why not, or a one-line summary
  int num_images = 0;
  int num_registered = 0;
  int num_points = 0;
  int num_tracks = 0;
  double mean_reprojection_error_px = 0.0;
  double mean_track_length = 0.0;
  std::pair<int, int> initial_pair{-1, -1};  // image indices (incremental mode)
  int num_local_ba = 0;
  int num_global_ba = 0;
  int num_merged_models = 0;              // second models merged in (SfmOptions::max_merged_models)
  std::vector<std::string> unregistered;  // "name: why"
  SfmTimings timings;
};

struct SfmResult {
  // One image per SfmProblem image (same order, ids 1..n), registered or not; cameras as given
  // (ids 1..m); points with ids 1..k and their tracks.
  SparseModel model;
  SfmReport report;
};

using SfmProgress = std::function<void(int registered, int total)>;

SfmResult RunIncrementalSfm(const SfmProblem& problem, const SfmOptions& options,
                            const SfmProgress& progress = {});

// T_cam_world[i]: the known pose of image i, or nullopt (registered by PnP if it can be). Needs
// at least two known poses; fewer is a bug of the caller (MAVIS_CHECK).
SfmResult RunKnownPoseSfm(const SfmProblem& problem,
                          const std::vector<std::optional<SE3d>>& T_cam_world,
                          const SfmOptions& options, const SfmProgress& progress = {});

}  // namespace mavis::recon
