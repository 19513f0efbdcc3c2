#pragma once

// PointRefinder: finds map points again that the KLT tracks have dropped (a track lost to
// blur, occlusion or the scale change of forward motion leaves its point behind, and a new
// corner at the same spot would only be triangulated once more, with a new scale error). The
// good points of the newest keyframes that no live track carries are projected with the
// current pose; each is matched to the FAST corners of the image within a few pixels of its
// projection by the ORB descriptor of its newest keyframe view (Hamming bound and Lowe's ratio
// among the corners in reach). The caller seeds tracks at the matched points' projections
// (ORB-SLAM's search-by-projection of the local map, on the thesis' KLT front end).

#include <unordered_set>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/slam/map.h"
#include "mavis/slam/slam_options.h"

namespace mavis::slam::internal {

struct RefoundPoint {
  MapPointId point_id = kInvalidMapPointId;
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();         // the projection: seed here
  Eigen::Vector2d corner_uv_px = Eigen::Vector2d::Zero();  // the matched FAST corner
  int distance = 0;                                        // Hamming
};

// Candidate points and their descriptors, taken from the map under its lock; the matching
// itself needs no lock.
struct RefindCandidates {
  std::vector<MapPointId> point_ids;
  std::vector<Eigen::Vector3d> points_map;
  cv::Mat descriptors;  // one row per point
};

class PointRefinder {
 public:
  PointRefinder(const SlamOptions& options, const CameraModel* camera);

  // The good points seen by the newest options.refind_keyframes keyframes, not in `tracked`,
  // that have a descriptor.
  RefindCandidates Collect(const Map& map, const std::unordered_set<MapPointId>& tracked) const;

  // Matches of the candidates in `image` at pose T_cam_map (uv_px: the projection), at least
  // min_track_distance_px from every pixel of `occupied_uv` (live tracks) and from each other,
  // within `radius_px` of the projection (0: options.refind_radius_px).
  std::vector<RefoundPoint> Match(const RefindCandidates& candidates, const SE3d& T_cam_map,
                                  const cv::Mat& image,
                                  const std::vector<Eigen::Vector2d>& occupied_uv,
                                  double radius_px = 0.0) const;

 private:
  SlamOptions options_;
  const CameraModel* camera_;
};

}  // namespace mavis::slam::internal
