#pragma once

// The state of SlamSystem shared by its source files (slam_system.cc: frames, keyframes and the
// mapping thread; slam_initialisation.cc; slam_tracking.cc; slam_relocalisation.cc: relocalisation,
// lost maps and map files). Private to the slam module.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <opencv2/core/mat.hpp>

#include "mavis/slam/internal/image_descriptors.h"
#include "mavis/slam/internal/initializer.h"
#include "mavis/slam/internal/keyframe_policy.h"
#include "mavis/slam/internal/local_mapper.h"
#include "mavis/slam/internal/point_refinder.h"
#include "mavis/slam/internal/relocalizer.h"
#include "mavis/slam/internal/rotation_aligner.h"
#include "mavis/slam/internal/track_set.h"
#include "mavis/slam/map.h"
#include "mavis/slam/slam_system.h"

namespace mavis::slam {
namespace internal {

using Clock = std::chrono::steady_clock;
inline double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

inline double FocalOf(const CameraModel& camera) {
  const CameraParameters p = camera.parameters();
  if (p.intrinsics.size() >= 2) return 0.5 * (p.intrinsics[0] + p.intrinsics[1]);
  return 500.0;
}

inline constexpr int kBaselineHistory = 20;  // running mean over the last 20 keyframe pairs

}  // namespace internal

struct SlamSystem::Impl {
  Impl(std::shared_ptr<const CameraModel> cam, const SlamOptions& opts)
      : camera(std::move(cam)),
        options(opts),
        focal_px(internal::FocalOf(*camera)),
        tracks(opts.tracker, camera.get()),
        initializer(opts, focal_px),
        mapper(opts, focal_px),
        relocalizer(opts, camera.get(), focal_px),
        refinder(opts, camera.get()),
        aligner(camera.get(), opts.align_width_px) {
    if (options.mapping_thread) worker = std::thread([this] { MappingLoop(); });
  }

  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(queue_mutex);
      stop = true;
    }
    queue_cv.notify_all();
    if (worker.joinable()) worker.join();
  }

  FrameResult Process(Timestamp t_ns, const cv::Mat& image);
  void CheckInput(Timestamp t_ns, const cv::Mat& image) const;
  void Initialise(Timestamp t_ns, const cv::Mat& image, FrameResult* result);
  void BuildInitialMap(Timestamp t_ns, const cv::Mat& image, const internal::InitAttempt& init,
                       FrameResult* result);
  void Track(Timestamp t_ns, const cv::Mat& image, FrameResult* result);
  void Relocalise(Timestamp t_ns, const cv::Mat& image, FrameResult* result);
  int RefindPoints(const cv::Mat& image, const SE3d& T_cam_map);
  void DeclareLost(const std::string& reason, FrameResult* result);
  // A frame that failed the tracking rules for `reason`: recovered by projection of the map from
  // T_pred (options.rescue_by_projection), else declared lost.
  void RescueOrLose(Timestamp t_ns, const cv::Mat& image, const SE3d& T_pred,
                    const std::string& reason, FrameResult* result);
  bool RescueByProjection(Timestamp t_ns, const cv::Mat& image, const SE3d& T_pred,
                          const std::string& reason, FrameResult* result);
  void GiveUpMap(const std::string& why, FrameResult* result);
  KeyframeId InsertKeyframe(Timestamp t_ns, const cv::Mat& image, const SE3d& T_map_cam);
  void HandOver(KeyframeId id, FrameResult* result);
  void MapKeyframe(KeyframeId id);
  void MappingLoop();
  void Flush();
  void ResetTrackingState();
  void RecomputeBaselines();
  SE3d PredictPose(Timestamp t_ns) const;
  // The rotation R_cur_prev since the previous frame measured in the images, when it differs
  // from `R_guess` by more than options.align_min_correction_deg; else nullopt (keep the guess).
  std::optional<SO3d> MeasureRotation(const SO3d& R_guess) const;
  // KLT start pixels and the derotation warp for a rotation R_cur_prev of the camera (unmapped
  // tracks; Track() overwrites the mapped ones with their projections).
  std::optional<Eigen::Matrix3d> DerotationWarp(const SO3d& R_cur_prev) const;
  void SetPose(Timestamp t_ns, const SE3d& T_cam_map);

  std::shared_ptr<const CameraModel> camera;
  SlamOptions options;
  double focal_px;
  internal::TrackSet tracks;
  internal::Initializer initializer;
  internal::LocalMapper mapper;
  internal::Relocalizer relocalizer;
  internal::PointRefinder refinder;
  internal::RotationAligner aligner;
  MetricMotionFn metric;
  internal::SmallImage small_prev, small_cur;  // the previous and this frame, for the aligner

  // Tracking state (the caller's thread only).
  TrackingState state = TrackingState::kInitialising;
  bool has_time = false;
  Timestamp last_t_ns = 0;
  std::int64_t frame_index = 0;
  int num_poses = 0;  // consecutive valid poses (constant-velocity model needs two)
  SE3d T_cam_map_prev, T_cam_map_prev2;
  Timestamp t_prev_ns = 0, t_prev2_ns = 0;
  int frames_since_keyframe = 0;
  int prev_num_mapped = 0;
  MapPointId point_watermark = 1;  // map.next_point_id when the last keyframe was made
  std::deque<double> baselines;
  bool map_loaded = false;
  int reloc_attempts = 0;
  int frames_since_detect = 0;
  Timestamp frame_dt_ns = 0;  // since the previous frame
  // Maps built (initialised or loaded); the current one has index maps_started - 1.
  int maps_started = 0;
  // Time lost on images with enough corners to relocalise with (reinit_after_lost_s).
  double lost_usable_s = 0.0;

  // The map, shared with the mapping thread.
  mutable std::mutex map_mutex;
  Map map;

  // Mapping thread.
  std::thread worker;
  std::mutex queue_mutex;
  std::condition_variable queue_cv;
  std::condition_variable idle_cv;
  std::deque<KeyframeId> queue;
  bool busy = false;
  bool stop = false;
};

}  // namespace mavis::slam
