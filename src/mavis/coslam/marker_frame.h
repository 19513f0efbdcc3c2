#pragma once

// The metric world frame of a map from fiducial markers of known placement (issue: "the metric
// world frame from known start poses or fiducial markers ... by scale + Kabsch"; the thesis fork
// of CoSLAM calibrates its global frame the same way, calibGlobal2Cam). The cameras' AprilTag
// detections are collected with the cameras' poses in the map frame; each marker corner seen
// from views far enough apart is triangulated in the map (multi-view, geometry/triangulation.h),
// and the corners of all markers against their known world positions give S_world_map by scale
// and Kabsch (metric_alignment.h). Works for a map at any scale (no start poses) and corrects a
// metric map's drift when the markers are seen later.
//
// Marker frame and corner order: features/april_tag.h. Deterministic.

#include <map>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/cameras/camera_model.h"
#include "mavis/features/april_tag.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/sim3.h"

namespace mavis::coslam {

struct KnownMarker {
  int id = 0;
  double size_m = 0.0;  // black square edge
  SE3d T_world_marker;
};

struct MarkerFrameOptions {
  double min_angle_deg = 2.0;     // a corner needs views whose rays differ by this much
  double max_error_px = 2.0;      // every view's reprojection error of a triangulated corner
  int min_corners = 8;            // triangulated corners (of two markers or more) to align
  int max_views_per_corner = 40;  // the most recent ones are kept
  double max_rms_m = 0.05;        // alignment residual above: rejected (a wrong placement?)

  void Check() const;  // throws InvalidOptions naming the field
};

struct MarkerFrameResult {
  bool ok = false;
  std::string reason;   // when !ok
  Sim3d S_world_map;    // p_world = S_world_map * p_map
  int num_markers = 0;  // with all four corners triangulated
  int num_corners = 0;
  double rms_m = 0.0;  // corner residual after the alignment, world metres
};

class MarkerWorldFrame {
 public:
  // Markers with duplicate ids or a non-positive size throw InvalidOptions.
  MarkerWorldFrame(std::vector<KnownMarker> markers, const MarkerFrameOptions& options = {});

  // One camera's detections at one step; T_map_cam: its pose in the map frame then. Detections
  // of unknown ids are ignored (counted in num_unknown_detections).
  void Add(const CameraModel& camera, const SE3d& T_map_cam,
           std::span<const features::AprilTagDetection> detections);

  MarkerFrameResult Solve() const;

  int num_unknown_detections() const { return num_unknown_; }

 private:
  struct View {
    SE3d T_cam_map;
    Eigen::Vector2d xn;
    double focal_px = 1.0;
  };
  std::map<int, KnownMarker> markers_;
  MarkerFrameOptions options_;
  std::map<std::pair<int, int>, std::vector<View>> views_;  // (marker id, corner) -> views
  int num_unknown_ = 0;
};

}  // namespace mavis::coslam
