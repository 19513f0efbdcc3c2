#pragma once

// Active image-based modeling in simulation (thesis chapter 6): the capture -> reconstruct ->
// evaluate -> plan loop on the `structure` scene.
//
//  0. An initial circle of views around the structure is rendered (640 x 368 colour, the Bebop's
//     stream).
//  1. All images so far are reconstructed with their known poses: SIFT features, pairs chosen by
//     pose (nearest views looking alike), known-pose SfM for the sparse anchors, the linear mesh
//     MVS, fusion and Poisson (recon/dense_reconstruction.h).
//  2. Coverage of the surface (nbv/coverage.h) with an MVS confidence from the fused points.
//  3. Next-best views, plane by plane from high to low (nbv/nbv_planner.h), flown by the
//     simulated Bebop 2 with the control module on its onboard estimate (plan_flight.h; the
//     initial circle too) and rendered where the vehicle truly is at each capture. The known
//     poses given to the reconstruction are those true capture poses (a stand-in for the
//     geotagged, SfM-refined poses of a real capture).
//  4. Repeat from 1 until max_iterations plans have been flown, the planner finds nothing, or
//     the reconstructed share of the region rises by less than min_coverage_gain.
// Every reconstruction is evaluated against the ground truth (accuracy and completeness as
// `mavis eval model`): completeness against the whole structure mesh and against the part of it
// a camera could see at all (the mesh's closed boxes have faces on the ground and under the
// roof that no view reaches; the targets are judged on the observable part, docs/nbv.md). The
// flight path's closest approach to the true scene is measured.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mavis/eval/model_accuracy.h"
#include "mavis/geometry/triangle_mesh.h"
#include "mavis/nbv/coverage.h"
#include "mavis/nbv/nbv_planner.h"
#include "mavis/pipelines/plan_flight.h"
#include "mavis/recon/dense_reconstruction.h"
#include "mavis/recon/feature_database.h"
#include "mavis/recon/incremental_sfm.h"
#include "mavis/recon/pair_matching.h"

namespace mavis::pipelines {

struct ActiveModelOptions {
  std::uint64_t scene_seed = 1;
  double texel_scale = 1.0;  // of the scene's textures (< 1: faster scene build, for tests)
  nbv::CameraView camera{.fx = 320.0,
                         .fy = 320.0,
                         .cx = 319.5,
                         .cy = 183.5,
                         .width = 640,
                         .height = 368,
                         .T_world_cam = {}};
  // Initial capture: a circle around the structure, looking at look_at_world.
  int initial_views = 64;
  double circle_radius_m = 12.5;
  double circle_height_m = 5.0;
  Eigen::Vector3d look_at_world = Eigen::Vector3d(2.5, 0.0, 1.5);  // between house and gate
  // The loop.
  int max_iterations = 5;             // plans flown
  int views_per_iteration = 8;        // planner budget per plan
  double min_coverage_gain = 0.01;    // stop when the reconstructed share rises less
  double region_half_size_m = 8.5;    // region of interest: this far around look_at in x (and y)
  double region_half_size_y_m = 6.0;  // in y; 0: region_half_size_m
  double region_height_m = 9.0;
  // Reconstruction.
  int match_neighbors = 10;                // each image with its nearest views by pose
  double match_max_axis_angle_deg = 80.0;  // and only those looking alike
  recon::SiftOptions sift;
  recon::MatchingOptions matching;
  recon::SfmOptions sfm;
  // Poisson trimmed by distance to the fused points (2 tau), not by a density quantile: a
  // quantile is relative, so the dense new views of one part would trim another (measured on
  // the cut-down e2e loop: completeness at 2 tau fell 79.8 -> 79.0 % with the quantile, rose
  // 78.0 -> 79.6 % with the distance).
  recon::DenseOptions dense = DefaultDenseOptions();
  bool reuse_depth_maps = true;  // an image's depth map is solved once, then fused as it is
  // Coverage and planning.
  nbv::CoverageOptions coverage;
  double confidence_radius_m = 0.1;  // FaceSupportConfidence
  nbv::NbvPlannerOptions planner;    // region and max_views are set from the fields above
  // The flight: the simulated Bebop 2 on its onboard estimate (plan_flight.h), or a kinematic
  // camera that is exactly where the plan says (fly_vehicle = false, for tests of the planning).
  bool fly_vehicle = true;
  PlanFlightOptions flight;
  // Evaluation.
  double tau_m = 0.05;
  static recon::DenseOptions DefaultDenseOptions();
  void Check() const;
  // The region of interest: region_half_size_m (_y_m) around look_at in x (y), from 0.5 m below the
  // planner's ground to region_height_m above it. The planner completes the surface in it and
  // the Poisson surface is built from the fused points in it.
  Eigen::AlignedBox3d RegionOfInterest() const;
};

// The flight that captured an iteration's new views.
struct FlightLeg {
  int num_captured = 0;
  int num_missed = 0;     // captures the vehicle did not reach in time (plan_flight.h)
  double flight_s = 0.0;  // simulated; 0 for the kinematic camera
  double tracking_rms_m = 0.0;
  double tracking_max_m = 0.0;
  double max_capture_error_m = 0.0;  // true camera position vs the planned one
  double final_drift_m = 0.0;        // onboard estimate vs truth at the end
  double render_s = 0.0;
  std::string status;
};

struct ActiveIteration {
  int index = 0;          // 0: the initial capture
  int num_images = 0;     // reconstructed in this iteration
  int num_new_views = 0;  // flown before it
  int num_registered = 0;
  int num_sparse_points = 0;
  int num_surface_faces = 0;
  TriangleMesh surface;
  std::vector<nbv::FaceState> face_states;  // per surface face
  nbv::CoverageSummary coverage;            // in the region of interest
  eval::ModelAccuracy accuracy;             // against the whole structure mesh
  eval::ModelAccuracy observable;  // completeness against its observable part (the target's)
  int num_reused_depth_maps = 0;
  nbv::NbvPlan plan;             // planned after this iteration (empty for the last)
  double flight_length_m = 0.0;  // cumulative, up to this iteration's images
  double recon_s = 0.0;          // features + matching + SfM + MVS
  double mvs_s = 0.0;
  double coverage_s = 0.0;
  double plan_s = 0.0;
  double plan_cpu_s = 0.0;  // process CPU time of the planning
  FlightLeg flight;         // that captured this iteration's new views
};

struct ActiveModelResult {
  std::vector<ActiveIteration> iterations;
  std::vector<SE3d> T_world_cams;                  // every image, in capture order
  std::vector<int> image_iteration;                // iteration that captured each image
  std::vector<Eigen::Vector3d> flight_path_world;  // the true path flown (10 Hz samples)
  double flight_length_m = 0.0;
  double flight_duration_s = 0.0;        // simulated (0 for the kinematic camera)
  std::string camera_path;               // "bebop2 on its estimate" or "kinematic"
  double min_distance_to_scene_m = 0.0;  // closest approach of the flight path
  std::string stop_reason;
  double wall_s = 0.0;
  TriangleMesh ground_truth;             // the structure's mesh
  TriangleMesh observable_ground_truth;  // its faces a camera could see (eval/observable_surface.h)
  double observable_fraction = 0.0;      // of the ground truth's area
};

using ActiveModelProgress = std::function<void(const std::string& message)>;

// Throws InvalidOptions for bad options, std::runtime_error when no OpenGL context exists.
ActiveModelResult RunActiveModel(const ActiveModelOptions& options,
                                 const ActiveModelProgress& progress = {});

// The run folder: iter_K/model.ply, iter_K/coverage.ply (faces coloured by state),
// iter_K/plan.csv, poses.tum (every image, T_world_cam, t = capture index in seconds),
// flight_path.csv, iterations.csv and metrics.json.
void WriteActiveModelRun(const std::filesystem::path& out, const ActiveModelResult& result);
std::string FormatActiveModelMetricsJson(const ActiveModelResult& result);

}  // namespace mavis::pipelines
