#pragma once

// Relocalizer (thesis Relocalizer::tryToRecover, with ORB in place of SIFT): the keyframes whose
// thumbnails are closest to the image (cost below max_thumbnail_cost) are tried in order; the
// ORB descriptors of each one's mapped tracks are matched against upright ORB at FAST corners of
// the image, and PnP-RANSAC on the matched points must keep reloc_min_matches inliers. The
// inlier pixels and their points seed the tracks of the frames that follow.
//
// SelectCandidates copies what it needs out of the map (call it under the map lock); Relocalise
// works on the copies.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/slam/map.h"
#include "mavis/slam/slam_options.h"

namespace mavis::slam::internal {

struct RelocCandidate {
  KeyframeId keyframe_id = kInvalidKeyframeId;
  double thumbnail_cost = 0.0;
  cv::Mat descriptors;  // of mapped, good points only
  std::vector<MapPointId> point_ids;
  std::vector<Eigen::Vector3d> points_map;
};

struct RelocResult {
  bool success = false;
  std::string reason;
  KeyframeId keyframe_id = kInvalidKeyframeId;
  SE3d T_cam_map;
  std::vector<Eigen::Vector2d> uv_px;  // PnP inliers
  std::vector<MapPointId> point_ids;
  int num_matches = 0;
  int num_inliers = 0;
  double rms_error_px = 0.0;
};

class Relocalizer {
 public:
  Relocalizer(const SlamOptions& options, const CameraModel* camera, double focal_px);

  std::vector<RelocCandidate> SelectCandidates(const Map& map, const cv::Mat& thumbnail,
                                               std::string* why_none) const;
  RelocResult Relocalise(const cv::Mat& image, const std::vector<RelocCandidate>& candidates,
                         int attempt) const;

 private:
  SlamOptions options_;
  const CameraModel* camera_;
  double focal_px_;
};

}  // namespace mavis::slam::internal
