#pragma once

// Relocalizer (thesis Relocalizer::tryToRecover, with ORB in place of SIFT): the keyframes whose
// thumbnails are closest to the image (cost below max_thumbnail_cost) are tried in order; the
// ORB descriptors of each one's mapped tracks are matched against upright ORB at FAST corners of
// the image, and PnP-RANSAC on the matched points must keep reloc_min_matches inliers. The
// inlier pixels and their points seed the tracks of the frames that follow.
//
// Beyond the thesis (ORB-SLAM's relocalisation): a PnP that keeps only reloc_min_pnp_inliers
// (fewer than reloc_min_matches) is not given up but verified. With its pose the points of the
// candidate and of the keyframes that share the most points with it (its local map) are
// projected into the image and matched to the FAST corners near their projection (PointRefinder),
// the pose is refined on all of them, and it is accepted with reloc_min_matches inliers. One
// keyframe's descriptors alone give 25-40 matches after a 1 s blackout of a slow flight, of which
// PnP keeps 10-20; the local map, searched where the pose puts it, gives enough.
//
// SelectCandidates copies what it needs out of the map (call it under the map lock); Relocalise
// works on the copies.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/slam/internal/point_refinder.h"
#include "mavis/slam/map.h"
#include "mavis/slam/slam_options.h"

namespace mavis::slam::internal {

struct RelocCandidate {
  KeyframeId keyframe_id = kInvalidKeyframeId;
  double thumbnail_cost = 0.0;
  cv::Mat descriptors;  // of mapped, good points only
  std::vector<MapPointId> point_ids;
  std::vector<Eigen::Vector3d> points_map;
  // The good points of the candidate and of its reloc_local_keyframes most covisible
  // keyframes, each with the descriptor of its newest view (the projection search).
  RefindCandidates local;
};

struct RelocResult {
  bool success = false;
  std::string reason;
  // The image had enough ORB corners to relocalise with (a failure then means the map does
  // not cover the view, not that the image is black or blank).
  bool image_usable = false;
  KeyframeId keyframe_id = kInvalidKeyframeId;
  SE3d T_cam_map;
  std::vector<Eigen::Vector2d> uv_px;  // PnP inliers
  std::vector<MapPointId> point_ids;
  int num_matches = 0;
  int num_inliers = 0;
  int num_pnp_inliers = 0;  // of the descriptor matches, before the projection search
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
  // Verifies a PnP pose with the candidate's local map; success with reloc_min_matches inliers.
  bool VerifyByProjection(const cv::Mat& image, const RelocCandidate& candidate,
                          const SE3d& T_cam_map, RelocResult* result) const;

  SlamOptions options_;
  const CameraModel* camera_;
  double focal_px_;
  PointRefinder refinder_;
};

}  // namespace mavis::slam::internal
