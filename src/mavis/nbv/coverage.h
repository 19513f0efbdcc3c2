#pragma once

// Coverage evaluation of a reconstructed model (thesis section 6, "coverage evaluation"): for
// every face of the mesh, the views that see it unoccluded, how they see it, and whether the
// multi-view stereo can have reconstructed it from them.
//
// A view sees a face when the face centroid projects into the image, lies between
// min_distance_m and max_distance_m from the camera centre, faces the camera within
// max_view_angle_deg of its normal, and the segment camera-centroid is free of the model
// (Embree ray query). A face is
//   reconstructed  seen by >= min_views_reconstructed views whose largest pairwise
//                  triangulation angle at the centroid is >= min_triangulation_angle_deg, and
//                  (when confidences are given) with confidence >= min_confidence;
//   weak           seen by at least one view but not reconstructed;
//   unseen         seen by none, or on the rim of a hole of the surface (Poisson leaves holes
//                  where the fused points were too sparse: their border faces are
//                  extrapolation, not measurement).

#include <cstdint>
#include <vector>

#include "mavis/geometry/triangle_mesh.h"
#include "mavis/nbv/camera_view.h"
#include "mavis/nbv/face_geometry.h"

namespace mavis::nbv {

struct CoverageOptions {
  // Visibility.
  double max_view_angle_deg = 60.0;  // between the face normal and the direction to the camera
  double min_distance_m = 0.2;
  double max_distance_m = 30.0;
  double image_margin_px = 0.0;       // centroid at least this far inside the image
  double ray_end_tolerance_m = 0.01;  // occlusion test ignores this much at the face end
  // Classification.
  int min_views_reconstructed = 3;           // thesis: k ~ 3
  double min_triangulation_angle_deg = 5.0;  // thesis: 5-10 degrees
  double min_confidence = 0.5;               // used only when confidences are given
  int hole_border_rings = 1;                 // 0: holes do not change the classification
  int num_threads = 2;                       // 0: all hardware threads

  void Check() const;  // throws InvalidOptions naming the field
};

enum class FaceState : std::uint8_t { kUnseen = 0, kWeak = 1, kReconstructed = 2 };
const char* FaceStateName(FaceState state);

struct FaceCoverage {
  int num_views = 0;
  double best_view_angle_deg = 180.0;  // smallest angle to the normal among its views
  double min_distance_m = 0.0;         // nearest of its views (0 when unseen)
  double max_triangulation_angle_deg = 0.0;
  double confidence = 1.0;  // the given MVS confidence, 1 when none was given
  bool on_hole_border = false;
  FaceState state = FaceState::kUnseen;
};

struct CoverageSummary {
  int num_faces = 0;
  int num_views = 0;
  double total_area_m2 = 0.0;
  double reconstructed_area_m2 = 0.0;
  double weak_area_m2 = 0.0;
  double unseen_area_m2 = 0.0;
  double hole_border_area_m2 = 0.0;  // part of unseen
  double reconstructed_fraction() const;
  double weak_fraction() const;
  double unseen_fraction() const;
};

struct CoverageResult {
  FaceGeometry geometry;
  std::vector<FaceCoverage> faces;
  std::vector<std::vector<int>> face_views;  // per face, indices into the views, ascending
  CoverageSummary summary;
  double seconds = 0.0;
};

// face_confidence: empty, or one value in [0, 1] per face (for example FaceSupportConfidence).
// Throws InputError for an inconsistent mesh or a confidence array of the wrong size, and
// InvalidOptions for bad options or views. An empty mesh gives an empty result.
CoverageResult EvaluateCoverage(const TriangleMesh& mesh, const std::vector<CameraView>& views,
                                const CoverageOptions& options,
                                const std::vector<double>& face_confidence = {});

// Largest angle (degrees) between the rays from `point` to any two of `centers`; 0 for fewer
// than two.
double MaxTriangulationAngleDeg(const Eigen::Vector3d& point,
                                const std::vector<Eigen::Vector3d>& centers);

// Summary of faces whose centroid lies in the axis-aligned box [box_min, box_max].
CoverageSummary SummarizeInBox(const CoverageResult& coverage, const Eigen::Vector3d& box_min,
                               const Eigen::Vector3d& box_max);

}  // namespace mavis::nbv
