#pragma once

// FeatureTracker: persistent KLT feature tracks over an image sequence. Each frame, the live
// tracks are followed into the new image (KltTracker, forward–backward checked), tracks that
// fail are dropped, tracks that crowd together are thinned (the younger one goes), and the
// GridDetector fills the grid cells left empty. Every track keeps its id for as long as it
// lives, and its age counts the frames it has been followed, so later stages (homography VO,
// SLAM triangulation) can tell new features from old ones.
//
// Ids start at 1 and are never reused (kInvalidTrackId = 0). Pixels: OpenCV convention.
// Deterministic: the same images (and predictions) give the same ids and positions.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/features/grid_detector.h"
#include "mavis/features/klt_tracker.h"

namespace mavis::features {

using TrackId = std::uint64_t;
inline constexpr TrackId kInvalidTrackId = 0;

struct FeatureTrack {
  TrackId id = kInvalidTrackId;
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();       // in the newest frame
  Eigen::Vector2d uv_prev_px = Eigen::Vector2d::Zero();  // in the frame before (= uv_px if age 0)
  int age = 0;               // frames followed since detection; 0: detected in the newest frame
  double score = 0.0;        // detection score (GridDetector)
  double fb_error_px = 0.0;  // forward–backward error of the last step
};

struct FeatureTrackerOptions {
  GridDetectorOptions detector{};
  KltTrackerOptions klt{};
  // Two tracks closer than this (drifted onto one spot) are thinned to the older one; 0: off.
  double min_track_distance_px = 2.0;
  // Detect in empty cells every this many frames (1: every frame).
  int detect_interval = 1;

  void Check() const;
};

// What happened to the tracks in the last Process call.
struct FeatureTrackerStats {
  int num_tracked = 0;       // followed into the new frame
  int num_not_found = 0;     // KltStatus::kNotFound
  int num_out_of_image = 0;  // KltStatus::kOutOfImage
  int num_fb_rejected = 0;   // KltStatus::kForwardBackward
  int num_thinned = 0;       // dropped for crowding
  int num_detected = 0;      // new tracks
  KltGain gain{};  // brightness change into the new frame (identity unless klt.gain_compensation)
};

class FeatureTracker {
 public:
  // Maps a point of the previous frame to its predicted pixel in the new one (e.g. the rotation
  // measured by a gyro); LK starts there.
  using Predictor = std::function<Eigen::Vector2d(const Eigen::Vector2d& uv_prev_px)>;

  explicit FeatureTracker(const FeatureTrackerOptions& options = {});

  // Follows the tracks into `image` (CV_8UC1, the size of the first image; else MAVIS_CHECK)
  // and detects new ones. Returns the live tracks, the tracked ones first (in the order they
  // had), then the new ones: a reference to tracks(), which RemoveTracks, Replenish and the
  // next Process change (copy what must outlive them).
  const std::vector<FeatureTrack>& Process(const cv::Mat& image, const Predictor& predict = {});

  // Drops tracks (e.g. outliers of a geometric model) so they are neither reported nor
  // followed any more; their cells get new corners at the next detection. Unknown ids are
  // ignored. Returns how many were removed.
  int RemoveTracks(std::span<const TrackId> ids);

  // Detects new tracks in the empty cells of `image`, which must be the image of the last
  // Process call (MAVIS_CHECK on its size): after RemoveTracks, so that emptied cells hold
  // tracks again one frame earlier than the next Process would make them.
  int Replenish(const cv::Mat& image);

  // Forgets all tracks and the previous image (ids keep counting up).
  void Reset();

  const std::vector<FeatureTrack>& tracks() const { return tracks_; }
  const FeatureTrackerStats& last_stats() const { return stats_; }
  int num_frames() const { return num_frames_; }
  const FeatureTrackerOptions& options() const { return options_; }

 private:
  void Thin();
  int DetectNew(const cv::Mat& image);

  FeatureTrackerOptions options_;
  GridDetector detector_;
  KltTracker klt_;
  KltPyramid prev_pyramid_;
  KltPyramid pyramid_;  // the new frame's, built into the buffers of the one before last
  std::vector<FeatureTrack> tracks_;
  FeatureTrackerStats stats_;
  TrackId next_id_ = 1;
  int num_frames_ = 0;
};

}  // namespace mavis::features
