#pragma once

// TrackSet: the live KLT tracks of the SLAM front end, each carrying its map point (if any).
// Unlike features::FeatureTracker it takes per-track predictions from the pose (map points
// projected with the constant-velocity pose, the others rotated), accepts tracks seeded at
// given pixels (relocalisation hands over its PnP inliers) and keeps mapped tracks when
// crowded tracks are thinned. Pixels: OpenCV convention; xn on the z = 1 plane.

#include <algorithm>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/features/feature_tracker.h"
#include "mavis/slam/map.h"

namespace mavis::slam::internal {

struct Track {
  features::TrackId id = features::kInvalidTrackId;
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d xn = Eigen::Vector2d::Zero();
  MapPointId point_id = kInvalidMapPointId;
  int age = 0;
};

class TrackSet {
 public:
  TrackSet(const features::FeatureTrackerOptions& options, const CameraModel* camera);

  // Builds the pyramid of `image` and follows the live tracks into it; `predicted_uv` is empty
  // or one start pixel per track. With `H_cur_prev` (a pixel homography from the previous image
  // into this one, e.g. K R K^-1 of the predicted rotation) the previous image is first warped
  // by it and the tracks are followed from the warped image: LK models a translation of its
  // window only, and a roll of 10-30 deg between frames turns the window's content beyond what
  // it converges on. Returns the number of tracks lost.
  int Advance(const cv::Mat& image, std::span<const Eigen::Vector2d> predicted_uv,
              const Eigen::Matrix3d* H_cur_prev = nullptr);
  // New corners in the empty cells of `image` (the image of the last Advance).
  int Detect(const cv::Mat& image);
  // A track at a given pixel of the last image (relocalisation). False if it cannot be
  // undistorted or lies within the border.
  bool Seed(const Eigen::Vector2d& uv_px, MapPointId point_id);
  void RemoveIf(const std::vector<char>& remove);  // one flag per track
  void Clear();  // forgets the tracks, keeps the last pyramid (ids keep counting)
  // New tracks get ids above `id`: a loaded map's keyframes hold the track ids of the flight
  // that made it, and triangulation pairs keyframe views by track id.
  void ReserveIdsAbove(features::TrackId id) { next_id_ = std::max(next_id_, id + 1); }

  std::vector<Track>& tracks() { return tracks_; }
  const std::vector<Track>& tracks() const { return tracks_; }

 private:
  bool Undistort(const Eigen::Vector2d& uv, Eigen::Vector2d* xn) const;
  void Thin();

  features::FeatureTrackerOptions options_;
  const CameraModel* camera_;
  features::GridDetector detector_;
  features::KltTracker klt_;
  features::KltPyramid prev_pyramid_;
  features::KltPyramid pyramid_;
  features::KltPyramid warped_pyramid_;
  cv::Mat prev_image_;  // the image of prev_pyramid_ (for the warp)
  std::vector<Track> tracks_;
  features::TrackId next_id_ = 1;
};

}  // namespace mavis::slam::internal
