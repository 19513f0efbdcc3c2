// SlamSystem: the frame loop (input checks, dispatch by state), keyframe insertion, the mapping
// thread and the read-out of the map. Initialisation, tracking and relocalisation (with lost
// maps and map files) are in slam_initialisation.cc, slam_tracking.cc and slam_relocalisation.cc.

#include "mavis/slam/slam_system.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/slam/internal/slam_system_impl.h"

namespace mavis::slam {

using internal::Clock;
using internal::kBaselineHistory;
using internal::MsSince;

std::string_view ToString(TrackingState state) {
  switch (state) {
    case TrackingState::kInitialising:
      return "INITIALISING";
    case TrackingState::kTracking:
      return "TRACKING";
    case TrackingState::kLost:
      return "LOST";
    case TrackingState::kRelocalised:
      return "RELOCALISED";
  }
  return "UNKNOWN";
}

namespace {

std::uint8_t GreyAt(const cv::Mat& image, const Eigen::Vector2d& uv) {
  const int x = std::clamp(static_cast<int>(std::lround(uv.x())), 0, image.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(uv.y())), 0, image.rows - 1);
  return image.at<std::uint8_t>(y, x);
}

}  // namespace

void SlamSystem::Impl::CheckInput(Timestamp t_ns, const cv::Mat& image) const {
  const std::string where = fmt::format("frame at t = {} ns", t_ns);
  if (image.empty()) throw InputError(where, 0, "empty image");
  if (image.type() != CV_8UC1) {
    throw InputError(where, 0,
                     fmt::format("image type {} channels {}: need 8-bit grey (CV_8UC1)",
                                 image.depth(), image.channels()));
  }
  if (image.cols != camera->width() || image.rows != camera->height()) {
    throw InputError(where, 0,
                     fmt::format("image is {}x{}, the camera is {}x{}", image.cols, image.rows,
                                 camera->width(), camera->height()));
  }
  if (has_time && t_ns <= last_t_ns) {
    throw InputError(
        where, 0,
        fmt::format("time {} ns is not after the previous frame's {} ns", t_ns, last_t_ns));
  }
}

FrameResult SlamSystem::Impl::Process(Timestamp t_ns, const cv::Mat& image) {
  CheckInput(t_ns, image);
  const auto start = Clock::now();
  frame_dt_ns = has_time ? t_ns - last_t_ns : 0;
  has_time = true;
  last_t_ns = t_ns;
  FrameResult result;
  result.t_ns = t_ns;
  small_cur = options.align_rotation ? aligner.Shrink(image) : internal::SmallImage{};
  switch (state) {
    case TrackingState::kInitialising:
      Initialise(t_ns, image, &result);
      break;
    case TrackingState::kTracking:
    case TrackingState::kRelocalised:
      Track(t_ns, image, &result);
      break;
    case TrackingState::kLost:
      Relocalise(t_ns, image, &result);
      break;
  }
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    result.health.num_keyframes = static_cast<int>(map.keyframes.size());
    result.health.num_map_points = map.NumGoodPoints();
  }
  result.health.num_tracks = static_cast<int>(tracks.tracks().size());
  result.map_index = std::max(0, maps_started - 1);
  small_prev = std::move(small_cur);
  ++frame_index;
  result.timings.total_ms = MsSince(start);
  return result;
}

void SlamSystem::Impl::ResetTrackingState() {
  num_poses = 0;
  frames_since_keyframe = 0;
  prev_num_mapped = 0;
}

KeyframeId SlamSystem::Impl::InsertKeyframe(Timestamp t_ns, const cv::Mat& image,
                                            const SE3d& T_map_cam) {
  Keyframe kf;
  kf.t_ns = t_ns;
  kf.T_map_cam = T_map_cam;
  std::vector<Eigen::Vector2d> uv;
  for (const internal::Track& t : tracks.tracks()) {
    KeyframeObservation obs;
    obs.uv_px = t.uv_px;
    obs.xn = t.xn;
    obs.track_id = t.id;
    obs.point_id = t.point_id;
    obs.grey = GreyAt(image, t.uv_px);
    kf.observations.push_back(obs);
    uv.push_back(t.uv_px);
  }
  kf.thumbnail = internal::MakeThumbnail(image, options.thumbnail_width_px);
  kf.descriptors = internal::DescribeAt(image, uv, &kf.descriptor_index);
  kf.IndexTracks();
  std::lock_guard<std::mutex> lock(map_mutex);
  kf.id = map.next_keyframe_id++;
  for (int i = 0; i < static_cast<int>(kf.observations.size()); ++i) {
    KeyframeObservation& obs = kf.observations[i];
    if (obs.point_id == kInvalidMapPointId) continue;
    MapPoint* p = map.FindPoint(obs.point_id);
    if (p == nullptr || !p->good()) {
      obs.point_id = kInvalidMapPointId;
      continue;
    }
    p->observations.push_back({kf.id, i});
  }
  const KeyframeId id = kf.id;
  map.keyframes.emplace(id, std::move(kf));
  point_watermark = map.next_point_id;
  return id;
}

void SlamSystem::Impl::RecomputeBaselines() {
  std::lock_guard<std::mutex> lock(map_mutex);
  baselines.clear();
  const Keyframe* prev = nullptr;
  for (const auto& [id, kf] : map.keyframes) {
    if (prev != nullptr) {
      baselines.push_back((kf.T_map_cam.translation() - prev->T_map_cam.translation()).norm());
      if (static_cast<int>(baselines.size()) > kBaselineHistory) baselines.pop_front();
    }
    prev = &kf;
  }
}

void SlamSystem::Impl::HandOver(KeyframeId id, FrameResult* result) {
  (void)result;
  if (options.mapping_thread) {
    {
      std::lock_guard<std::mutex> lock(queue_mutex);
      queue.push_back(id);
    }
    queue_cv.notify_one();
  } else {
    MapKeyframe(id);
  }
}

void SlamSystem::Impl::MapKeyframe(KeyframeId id) {
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    mapper.Triangulate(&map, id);
  }
  std::optional<internal::BundleJob> job;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    job = mapper.PrepareBundle(map);
  }
  if (job) {
    mapper.SolveBundle(&*job);
    std::lock_guard<std::mutex> lock(map_mutex);
    mapper.ApplyBundle(*job, &map);
    mapper.CullKeyframes(&map);
  }
}

void SlamSystem::Impl::MappingLoop() {
  for (;;) {
    KeyframeId id = kInvalidKeyframeId;
    {
      std::unique_lock<std::mutex> lock(queue_mutex);
      queue_cv.wait(lock, [this] { return stop || !queue.empty(); });
      if (stop) return;
      id = queue.front();
      queue.pop_front();
      busy = true;
    }
    try {
      MapKeyframe(id);
    } catch (const std::exception& e) {
      spdlog::error("slam: mapping of keyframe {} failed: {}", id, e.what());
    }
    {
      std::lock_guard<std::mutex> lock(queue_mutex);
      busy = false;
    }
    idle_cv.notify_all();
  }
}

void SlamSystem::Impl::Flush() {
  if (!options.mapping_thread) return;
  std::unique_lock<std::mutex> lock(queue_mutex);
  idle_cv.wait(lock, [this] { return queue.empty() && !busy; });
}

SlamSystem::SlamSystem(std::shared_ptr<const CameraModel> camera, const SlamOptions& options)
    : options_(options) {
  options_.Check();
  MAVIS_CHECK(camera != nullptr, "SlamSystem needs a camera");
  impl_ = std::make_unique<Impl>(std::move(camera), options_);
}

SlamSystem::~SlamSystem() = default;

FrameResult SlamSystem::ProcessFrame(Timestamp t_ns, const cv::Mat& image) {
  return impl_->Process(t_ns, image);
}

void SlamSystem::Flush() { impl_->Flush(); }

void SlamSystem::SetMetricMotion(MetricMotionFn fn) { impl_->metric = std::move(fn); }

std::vector<KeyframeInfo> SlamSystem::Keyframes() const {
  std::lock_guard<std::mutex> lock(impl_->map_mutex);
  std::vector<KeyframeInfo> out;
  for (const auto& [id, kf] : impl_->map.keyframes) out.push_back({id, kf.t_ns, kf.T_map_cam});
  return out;
}

std::vector<MapPointInfo> SlamSystem::MapPoints() const {
  std::lock_guard<std::mutex> lock(impl_->map_mutex);
  std::vector<MapPointInfo> out;
  for (const auto& [id, p] : impl_->map.points) {
    if (!p.good()) continue;
    out.push_back({id, p.point_map, p.covariance, static_cast<int>(p.observations.size()),
                   p.first_seen_ns, p.grey});
  }
  return out;
}

}  // namespace mavis::slam
