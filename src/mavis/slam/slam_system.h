#pragma once

// SlamSystem: monocular keyframe SLAM (thesis ch.4, after the author's MoSLAM): KLT tracks
// propagated to map points, robust pose-only tracking, keyframe rules, a mapping thread with
// triangulation, local bundle adjustment and culling, and relocalisation after tracking loss by
// keyframe thumbnail retrieval + ORB matching + PnP. One call per image; the caller owns time.
//
// Frames: the map frame M is the first keyframe's camera frame at the scale that puts the
// second keyframe at unit distance (or a metric scale from the initialisation hook);
// T_map_cam maps camera coordinates to the map. Time: int64 ns, strictly increasing.
//
// Bad input (empty image, wrong size or type, time not increasing) throws InputError; a frame
// the system cannot use (too dark, too few features, tracking failure) is a state, not an
// exception. Deterministic when options.mapping_thread is false (mapping runs inline after the
// frame that made the keyframe).

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/slam/slam_options.h"

namespace mavis::slam {

enum class TrackingState : std::uint8_t {
  kInitialising,  // no map yet; FrameResult::reason says what it waits for
  kTracking,
  kLost,         // reason says why; relocalisation is tried on every frame
  kRelocalised,  // the first frame tracked again after kLost (then kTracking)
};
std::string_view ToString(TrackingState state);

// Health of one frame, for the per-frame CSV and for callers that gate on quality.
struct FrameHealth {
  int num_tracks = 0;         // live KLT tracks
  int num_mapped_tracks = 0;  // of them, associated with a map point
  int num_inliers = 0;        // pose inliers
  double track_ratio = 0.0;   // surviving mapped tracks / mapped tracks of the previous frame
  double reprojection_rms_px = 0.0;
  int num_keyframes = 0;
  int num_map_points = 0;
};

// Milliseconds per stage of the frame (0 for stages not run).
struct StageTimings {
  double undistort_ms = 0.0;
  double klt_ms = 0.0;
  double pose_ms = 0.0;
  double keyframe_ms = 0.0;  // decision + hand-over (or inline mapping when single-threaded)
  double refind_ms = 0.0;    // re-finding dropped map points by projection (some frames)
  double initialise_ms = 0.0;
  double relocalise_ms = 0.0;
  double total_ms = 0.0;
};

struct FrameResult {
  Timestamp t_ns = 0;
  TrackingState state = TrackingState::kInitialising;
  // Empty while tracking (a frame kept by re-finding the map by projection says so); otherwise
  // why initialising / lost.
  std::string reason;
  bool pose_valid = false;
  SE3d T_map_cam;
  bool is_keyframe = false;
  // Which map T_map_cam is in: 0 for the first (or a loaded) map, one more for each map started
  // after a lost map was given up (SlamOptions::reinit_after_lost_s) or a young one discarded.
  // Poses of different maps are in different frames and scales.
  int map_index = 0;
  FrameHealth health;
  StageTimings timings;
};

struct KeyframeInfo {
  std::uint64_t id = 0;
  Timestamp t_ns = 0;
  SE3d T_map_cam;
};

struct MapPointInfo {
  std::uint64_t id = 0;
  Eigen::Vector3d point_map = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  int num_observations = 0;
  Timestamp first_seen_ns = 0;
  std::uint8_t grey = 0;  // intensity at the first observation
};

// Metric hook for IMU/odometry-aided initialisation (the fusion issue): the metric translation
// of the camera between two times, or nullopt if unknown. The vector is the camera centre at t1
// expressed in the camera frame at t0 (p_cam0 = t_cam0_cam1, metres), which an IMU-aided
// filter predicts from its body motion and T_body_cam. When set, an initialisation is rejected
// while the motion is unknown, below options.init_min_metric_translation_m or more than
// options.init_max_direction_error_deg away from the two-view translation, and the map takes the
// metric scale (the map frame is then metric).
using MetricMotionFn =
    std::function<std::optional<Eigen::Vector3d>(Timestamp t0_ns, Timestamp t1_ns)>;

class SlamSystem {
 public:
  SlamSystem(std::shared_ptr<const CameraModel> camera, const SlamOptions& options);
  ~SlamSystem();  // joins the mapping thread
  SlamSystem(const SlamSystem&) = delete;
  SlamSystem& operator=(const SlamSystem&) = delete;

  FrameResult ProcessFrame(Timestamp t_ns, const cv::Mat& image);

  // Waits until the mapping thread has processed every keyframe handed to it.
  void Flush();

  void SetMetricMotion(MetricMotionFn fn);

  std::vector<KeyframeInfo> Keyframes() const;
  std::vector<MapPointInfo> MapPoints() const;

  // The map in slam's own versioned binary format (keyframes with thumbnails, descriptors and
  // observations, points with covariances). LoadMap replaces the current map and puts the system
  // in kLost, so that the next frames relocalise into the loaded map. Truncated or foreign data:
  // InputError naming what is wrong.
  void SaveMap(std::ostream& out) const;
  void LoadMap(std::istream& in);

  const SlamOptions& options() const { return options_; }

 private:
  struct Impl;
  SlamOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavis::slam
