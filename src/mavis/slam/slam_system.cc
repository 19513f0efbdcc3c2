#include "mavis/slam/slam_system.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/pose_optimizer.h"
#include "mavis/geometry/triangulation.h"
#include "mavis/slam/internal/image_descriptors.h"
#include "mavis/slam/internal/initializer.h"
#include "mavis/slam/internal/keyframe_policy.h"
#include "mavis/slam/internal/local_mapper.h"
#include "mavis/slam/internal/point_refinder.h"
#include "mavis/slam/internal/relocalizer.h"
#include "mavis/slam/internal/track_set.h"
#include "mavis/slam/map.h"
#include "mavis/slam/map_io.h"

namespace mavis::slam {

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

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

constexpr int kBaselineHistory = 20;  // running mean over the last 20 keyframe pairs

double FocalOf(const CameraModel& camera) {
  const CameraParameters p = camera.parameters();
  if (p.intrinsics.size() >= 2) return 0.5 * (p.intrinsics[0] + p.intrinsics[1]);
  return 500.0;
}

std::uint8_t GreyAt(const cv::Mat& image, const Eigen::Vector2d& uv) {
  const int x = std::clamp(static_cast<int>(std::lround(uv.x())), 0, image.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(uv.y())), 0, image.rows - 1);
  return image.at<std::uint8_t>(y, x);
}

}  // namespace

struct SlamSystem::Impl {
  Impl(std::shared_ptr<const CameraModel> cam, const SlamOptions& opts)
      : camera(std::move(cam)),
        options(opts),
        focal_px(FocalOf(*camera)),
        tracks(opts.tracker, camera.get()),
        initializer(opts, focal_px),
        mapper(opts, focal_px),
        relocalizer(opts, camera.get(), focal_px),
        refinder(opts, camera.get()) {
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
  void GiveUpMap(const std::string& why, FrameResult* result);
  KeyframeId InsertKeyframe(Timestamp t_ns, const cv::Mat& image, const SE3d& T_map_cam);
  void HandOver(KeyframeId id, FrameResult* result);
  void MapKeyframe(KeyframeId id);
  void MappingLoop();
  void Flush();
  void ResetTrackingState();
  void RecomputeBaselines();
  SE3d PredictPose(Timestamp t_ns) const;
  void SetPose(Timestamp t_ns, const SE3d& T_cam_map);

  std::shared_ptr<const CameraModel> camera;
  SlamOptions options;
  double focal_px;
  internal::TrackSet tracks;
  internal::Initializer initializer;
  internal::LocalMapper mapper;
  internal::Relocalizer relocalizer;
  internal::PointRefinder refinder;
  MetricMotionFn metric;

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
  ++frame_index;
  result.timings.total_ms = MsSince(start);
  return result;
}

void SlamSystem::Impl::ResetTrackingState() {
  num_poses = 0;
  frames_since_keyframe = 0;
  prev_num_mapped = 0;
}

SE3d SlamSystem::Impl::PredictPose(Timestamp t_ns) const {
  if (num_poses < 2 || t_prev_ns <= t_prev2_ns) return T_cam_map_prev;
  const SE3d delta = T_cam_map_prev * T_cam_map_prev2.inverse();
  const double ratio = static_cast<double>(t_ns - t_prev_ns) / (t_prev_ns - t_prev2_ns);
  return SE3d::Exp(delta.Log() * std::min(ratio, 3.0)) * T_cam_map_prev;
}

void SlamSystem::Impl::SetPose(Timestamp t_ns, const SE3d& T_cam_map) {
  T_cam_map_prev2 = T_cam_map_prev;
  t_prev2_ns = t_prev_ns;
  T_cam_map_prev = T_cam_map;
  t_prev_ns = t_ns;
  ++num_poses;
}

void SlamSystem::Impl::Initialise(Timestamp t_ns, const cv::Mat& image, FrameResult* result) {
  auto start = Clock::now();
  tracks.Advance(image, {});
  const int lost_cells =
      options.tracker.detector.max_features - static_cast<int>(tracks.tracks().size());
  if (++frames_since_detect >= options.detect_interval || !initializer.has_reference() ||
      lost_cells > options.tracker.detector.max_features / 3) {
    tracks.Detect(image);
    frames_since_detect = 0;
  }
  result->timings.klt_ms = MsSince(start);
  start = Clock::now();
  const internal::InitAttempt init = initializer.Step(t_ns, image, tracks.tracks(), metric);
  result->state = TrackingState::kInitialising;
  if (init.success) {
    BuildInitialMap(t_ns, image, init, result);
  } else {
    result->reason = init.reason;
  }
  result->timings.initialise_ms = MsSince(start);
}

void SlamSystem::Impl::BuildInitialMap(Timestamp t_ns, const cv::Mat& image,
                                       const internal::InitAttempt& init, FrameResult* result) {
  const internal::InitReference& ref = *initializer.reference();
  const SE3d T_map_cur = init.T_cur_ref.inverse();
  std::unordered_map<features::TrackId, MapPointId> point_of_track;
  KeyframeId kf0, kf1;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    map.Clear();
  }
  // The first keyframe from the stored candidate frame: swap its tracks in for a moment.
  {
    std::vector<internal::Track> live = tracks.tracks();
    tracks.tracks() = ref.tracks;
    kf0 = InsertKeyframe(ref.t_ns, ref.image, SE3d());
    tracks.tracks() = live;
  }
  kf1 = InsertKeyframe(t_ns, image, T_map_cur);

  TriangulationOptions tri;
  tri.focal_px = focal_px;
  tri.sigma_px = options.triangulation_sigma_px;
  tri.min_angle_deg = 0.5;
  tri.max_error_px = options.init_max_error_px * 2.0;
  const std::array<SE3d, 2> poses = {SE3d(), init.T_cur_ref};
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    Keyframe& k0 = *map.FindKeyframe(kf0);
    Keyframe& k1 = *map.FindKeyframe(kf1);
    for (size_t i = 0; i < init.track_ids.size(); ++i) {
      const int i0 = k0.FindTrack(init.track_ids[i]);
      const int i1 = k1.FindTrack(init.track_ids[i]);
      if (i0 < 0 || i1 < 0) continue;
      const std::array<Eigen::Vector2d, 2> xs = {k0.observations[i0].xn, k1.observations[i1].xn};
      const TriangulatedPoint p = TriangulatePoint(poses, xs, tri);
      if (!p.ok()) continue;
      MapPoint point;
      point.id = map.next_point_id++;
      point.point_map = p.point_world;
      point.covariance = p.covariance;
      point.first_seen_ns = ref.t_ns;
      point.grey = k0.observations[i0].grey;
      point.observations = {{kf0, i0}, {kf1, i1}};
      k0.observations[i0].point_id = point.id;
      k1.observations[i1].point_id = point.id;
      point_of_track[init.track_ids[i]] = point.id;
      map.points.emplace(point.id, std::move(point));
    }
  }
  // Two-keyframe bundle adjustment (gauge: first pose and the baseline held).
  std::optional<internal::BundleJob> job;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    job = mapper.PrepareBundle(map);
  }
  if (job) {
    mapper.SolveBundle(&*job);
    std::lock_guard<std::mutex> lock(map_mutex);
    mapper.ApplyBundle(*job, &map);
  }
  SE3d T_map_cam1;
  int num_points = 0;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    T_map_cam1 = map.FindKeyframe(kf1)->T_map_cam;
    num_points = map.NumGoodPoints();
    for (internal::Track& t : tracks.tracks()) {
      const auto it = point_of_track.find(t.id);
      const MapPoint* p = it == point_of_track.end() ? nullptr : map.FindPoint(it->second);
      t.point_id = (p != nullptr && p->good()) ? p->id : kInvalidMapPointId;
    }
    point_watermark = map.next_point_id;
  }
  if (num_points < options.init_min_inliers / 2) {
    result->reason =
        fmt::format("initial map kept only {} points after bundle adjustment", num_points);
    std::lock_guard<std::mutex> lock(map_mutex);
    map.Clear();
    initializer.Reset();
    return;
  }
  ++maps_started;
  RecomputeBaselines();
  ResetTrackingState();
  SetPose(ref.t_ns, SE3d());
  SetPose(t_ns, T_map_cam1.inverse());
  // Scale the velocity down to one frame: PredictPose uses the ratio of the time steps.
  state = TrackingState::kTracking;
  result->state = TrackingState::kTracking;
  result->pose_valid = true;
  result->T_map_cam = T_map_cam1;
  result->is_keyframe = true;
  result->health.num_inliers = num_points;
  prev_num_mapped = 0;
  for (const internal::Track& t : tracks.tracks()) {
    prev_num_mapped += t.point_id != kInvalidMapPointId ? 1 : 0;
  }
  result->health.num_mapped_tracks = prev_num_mapped;
  spdlog::info("slam: initialised at t = {} s from {} points, median parallax {:.1f} deg",
               FormatSeconds(t_ns), num_points, init.median_parallax_deg);
  initializer.Reset();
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

void SlamSystem::Impl::DeclareLost(const std::string& reason, FrameResult* result) {
  tracks.Clear();
  ResetTrackingState();
  int num_keyframes = 0;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    num_keyframes = static_cast<int>(map.keyframes.size());
  }
  if (!map_loaded && num_keyframes < 3) {
    // A map this young is cheaper to rebuild than to relocalise into.
    Flush();
    {
      std::lock_guard<std::mutex> lock(map_mutex);
      map.Clear();
    }
    initializer.Reset();
    state = TrackingState::kInitialising;
    result->state = TrackingState::kInitialising;
    result->reason = fmt::format(
        "tracking lost with {} keyframes ({}): map discarded, "
        "initialising again",
        num_keyframes, reason);
    return;
  }
  state = TrackingState::kLost;
  result->state = TrackingState::kLost;
  result->reason = reason;
  lost_usable_s = 0.0;
  spdlog::debug("slam: lost: {}", reason);
}

void SlamSystem::Impl::GiveUpMap(const std::string& why, FrameResult* result) {
  Flush();
  int num_keyframes = 0;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    num_keyframes = static_cast<int>(map.keyframes.size());
    map.Clear();
  }
  tracks.Clear();
  initializer.Reset();
  ResetTrackingState();
  frames_since_detect = 0;
  state = TrackingState::kInitialising;
  result->state = TrackingState::kInitialising;
  result->reason = fmt::format(
      "map of {} keyframes given up after {:.1f} s lost on usable images ({}): initialising a "
      "new map",
      num_keyframes, lost_usable_s, why);
  spdlog::warn("slam: {}", result->reason);
  lost_usable_s = 0.0;
}

void SlamSystem::Impl::Track(Timestamp t_ns, const cv::Mat& image, FrameResult* result) {
  auto start = Clock::now();
  std::vector<internal::Track>& live = tracks.tracks();
  // Points that mapping made since the last frame, and the positions of the mapped tracks.
  std::unordered_map<MapPointId, Eigen::Vector3d> positions;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    if (!map.new_track_points.empty()) {
      std::unordered_map<features::TrackId, MapPointId> fresh(map.new_track_points.begin(),
                                                              map.new_track_points.end());
      map.new_track_points.clear();
      for (internal::Track& t : live) {
        if (t.point_id != kInvalidMapPointId) continue;
        const auto it = fresh.find(t.id);
        if (it != fresh.end()) t.point_id = it->second;
      }
    }
    std::vector<char> remove(live.size(), 0);
    for (size_t i = 0; i < live.size(); ++i) {
      if (live[i].point_id == kInvalidMapPointId) continue;
      const MapPoint* p = map.FindPoint(live[i].point_id);
      if (p == nullptr || !p->good()) {
        remove[i] = 1;  // a point turned false: its track goes with it
        continue;
      }
      positions[p->id] = p->point_map;
    }
    tracks.RemoveIf(remove);
  }
  const SE3d T_pred = PredictPose(t_ns);
  const SO3d R_delta = T_pred.rotation() * T_cam_map_prev.rotation().inverse();
  std::vector<Eigen::Vector2d> predicted(live.size());
  // Mapped tracks that the predicted pose moves out of the image are not tracking failures:
  // in a turn most of the view leaves, and counting those would declare the frame lost.
  std::unordered_set<features::TrackId> leaving;
  const double margin_px = options.tracker.detector.border_px + options.tracker.klt.border_px;
  int num_mapped_before = 0;
  for (size_t i = 0; i < live.size(); ++i) {
    Eigen::Vector3d p_cam;
    const bool mapped = live[i].point_id != kInvalidMapPointId;
    if (mapped) {
      p_cam = T_pred * positions[live[i].point_id];
    } else {
      p_cam = R_delta * Eigen::Vector3d(live[i].xn.x(), live[i].xn.y(), 1.0);
    }
    const bool projects = camera->Project(p_cam, &predicted[i]);
    if (mapped) {
      if (projects && camera->InImage(predicted[i], margin_px)) {
        ++num_mapped_before;
      } else {
        leaving.insert(live[i].id);
      }
    }
    if (!projects || !camera->InImage(predicted[i])) predicted[i] = live[i].uv_px;
  }
  tracks.Advance(image, predicted);
  result->timings.klt_ms = MsSince(start);

  start = Clock::now();
  std::vector<PoseObservation> obs;
  std::vector<int> obs_track;
  for (int i = 0; i < static_cast<int>(live.size()); ++i) {
    if (live[i].point_id == kInvalidMapPointId) continue;
    PoseObservation o;
    o.x_normalized = live[i].xn;
    o.point_world = positions[live[i].point_id];
    obs.push_back(o);
    obs_track.push_back(i);
  }
  const int num_mapped = static_cast<int>(obs.size());
  int num_expected_survivors = 0;
  for (const internal::Track& t : live) {
    num_expected_survivors += t.point_id != kInvalidMapPointId && !leaving.count(t.id) ? 1 : 0;
  }
  result->health.num_mapped_tracks = num_mapped;
  result->health.track_ratio =
      num_mapped_before > 0 ? static_cast<double>(num_expected_survivors) / num_mapped_before : 0.0;
  if (result->health.track_ratio < options.min_track_ratio) {
    result->timings.pose_ms = MsSince(start);
    DeclareLost(fmt::format("only {} of {} mapped tracks in view survived ({:.0f} % < {:.0f} %)",
                            num_expected_survivors, num_mapped_before,
                            100.0 * result->health.track_ratio, 100.0 * options.min_track_ratio),
                result);
    return;
  }
  PoseOptimizerOptions po;
  po.focal_px = focal_px;
  po.huber_px = options.pose_huber_px;
  po.outlier_px = options.max_reprojection_error_px;
  po.outlier_rounds = 2;
  po.max_iterations = 10;
  po.min_inliers = std::min(options.min_pose_inliers, 6);
  const PoseOptimizerResult pose = OptimizePose(T_pred, obs, po);
  result->timings.pose_ms = MsSince(start);
  const double outlier_ratio =
      num_mapped > 0 ? 1.0 - static_cast<double>(pose.num_inliers) / num_mapped : 1.0;
  if (!pose.success) {
    DeclareLost(fmt::format("pose optimisation failed: {}", pose.message), result);
    return;
  }
  if (outlier_ratio > options.max_outlier_ratio) {
    DeclareLost(fmt::format("{:.0f} % of {} mapped tracks are pose outliers (> {:.0f} %)",
                            100.0 * outlier_ratio, num_mapped, 100.0 * options.max_outlier_ratio),
                result);
    return;
  }
  if (pose.num_inliers < options.min_pose_inliers) {
    DeclareLost(
        fmt::format("only {} pose inliers, need {}", pose.num_inliers, options.min_pose_inliers),
        result);
    return;
  }

  // The thesis' outlier rule: a point that was rarely well tracked turns false; a point with a
  // good history only loses this association.
  {
    std::vector<char> remove(live.size(), 0);
    std::lock_guard<std::mutex> lock(map_mutex);
    for (size_t k = 0; k < obs.size(); ++k) {
      const double e = pose.errors_px[k];
      MapPoint* p = map.FindPoint(live[obs_track[k]].point_id);
      if (p == nullptr) continue;
      if (e > options.max_reprojection_error_px) {
        ++p->num_outlier_frames;
        if (p->num_good_frames < options.outlier_frames_to_false) map.SetPointFalse(p->id);
        remove[obs_track[k]] = 1;
      } else if (e < options.small_reprojection_error_px) {
        ++p->num_good_frames;
      }
    }
    tracks.RemoveIf(remove);
  }
  SetPose(t_ns, pose.T_cam_world);
  const SE3d T_map_cam = pose.T_cam_world.inverse();
  result->pose_valid = true;
  result->T_map_cam = T_map_cam;
  result->state = TrackingState::kTracking;
  result->health.num_inliers = pose.num_inliers;
  result->health.reprojection_rms_px = pose.rms_error_px;
  state = TrackingState::kTracking;

  // Keyframe decision (new corners first, so that the keyframe holds them).
  start = Clock::now();
  ++frames_since_keyframe;
  int mapped_now = 0, old_mapped = 0, new_mapped = 0;
  for (const internal::Track& t : live) {
    if (t.point_id == kInvalidMapPointId) continue;
    ++mapped_now;
    (t.point_id < point_watermark ? old_mapped : new_mapped) += 1;
  }
  const bool starving = mapped_now < options.keyframe_min_mapped_tracks;
  if (++frames_since_detect >= options.detect_interval || starving) {
    // Dropped points first, so that they take their cells before new corners do.
    if (options.refind_points && mapped_now < options.refind_below_mapped_tracks) {
      const auto refind_start = Clock::now();
      const int refound = RefindPoints(image, pose.T_cam_world);
      mapped_now += refound;
      old_mapped += refound;  // points of earlier keyframes
      result->timings.refind_ms = MsSince(refind_start);
    }
    tracks.Detect(image);
    frames_since_detect = 0;
  }
  internal::KeyframeQuery q;
  q.frames_since_keyframe = frames_since_keyframe;
  q.center_map = T_map_cam.translation();
  q.num_tracks = static_cast<int>(live.size());
  q.num_mapped = mapped_now;
  q.num_old_mapped = old_mapped;
  q.num_new_mapped = new_mapped;
  double sum = 0.0;
  for (double b : baselines) sum += b;
  q.mean_baseline = baselines.empty() ? 0.0 : sum / baselines.size();
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    int k = 0;
    for (auto it = map.keyframes.rbegin();
         it != map.keyframes.rend() && k < options.keyframe_active; ++it, ++k) {
      q.active_centers_map.push_back(it->second.T_map_cam.translation());
    }
  }
  const internal::KeyframeDecision decision = internal::DecideKeyframe(q, options);
  if (decision.insert) {
    if (!q.active_centers_map.empty()) {
      baselines.push_back((q.center_map - q.active_centers_map.front()).norm());
      if (static_cast<int>(baselines.size()) > kBaselineHistory) baselines.pop_front();
    }
    const KeyframeId id = InsertKeyframe(t_ns, image, T_map_cam);
    frames_since_keyframe = 0;
    result->is_keyframe = true;
    HandOver(id, result);
  }
  result->timings.keyframe_ms = MsSince(start);
  prev_num_mapped = mapped_now;
}

int SlamSystem::Impl::RefindPoints(const cv::Mat& image, const SE3d& T_cam_map) {
  std::unordered_set<MapPointId> tracked;
  std::vector<Eigen::Vector2d> occupied;  // mapped tracks; an unmapped one yields to a point
  for (const internal::Track& t : tracks.tracks()) {
    if (t.point_id == kInvalidMapPointId) continue;
    tracked.insert(t.point_id);
    occupied.push_back(t.uv_px);
  }
  internal::RefindCandidates candidates;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    candidates = refinder.Collect(map, tracked);
  }
  int seeded = 0;
  for (const internal::RefoundPoint& f : refinder.Match(candidates, T_cam_map, image, occupied)) {
    seeded += tracks.Seed(f.uv_px, f.point_id) ? 1 : 0;
  }
  return seeded;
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

void SlamSystem::Impl::Relocalise(Timestamp t_ns, const cv::Mat& image, FrameResult* result) {
  const auto start = Clock::now();
  result->state = TrackingState::kLost;
  tracks.Advance(image, {});
  const cv::Mat thumbnail = internal::MakeThumbnail(image, options.thumbnail_width_px);
  std::string why;
  std::vector<internal::RelocCandidate> candidates;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    candidates = relocalizer.SelectCandidates(map, thumbnail, &why);
  }
  const internal::RelocResult reloc = relocalizer.Relocalise(image, candidates, reloc_attempts++);
  if (!reloc.success) {
    const std::string reason = candidates.empty() && reloc.image_usable ? why : reloc.reason;
    result->reason = "lost: " + reason;
    result->timings.relocalise_ms = MsSince(start);
    // Black or blank frames do not count: the camera may come back to the mapped view.
    if (reloc.image_usable) lost_usable_s += ToSeconds(frame_dt_ns);
    if (!map_loaded && options.reinit_after_lost_s > 0.0 &&
        lost_usable_s >= options.reinit_after_lost_s) {
      GiveUpMap(reason, result);
    }
    return;
  }
  tracks.Clear();
  for (size_t i = 0; i < reloc.uv_px.size(); ++i) tracks.Seed(reloc.uv_px[i], reloc.point_ids[i]);
  tracks.Detect(image);
  frames_since_detect = 0;
  ResetTrackingState();
  SetPose(t_ns, reloc.T_cam_map);
  state = TrackingState::kRelocalised;
  result->state = TrackingState::kRelocalised;
  result->pose_valid = true;
  result->T_map_cam = reloc.T_cam_map.inverse();
  result->health.num_inliers = reloc.num_inliers;
  result->health.num_mapped_tracks = static_cast<int>(reloc.uv_px.size());
  result->health.reprojection_rms_px = reloc.rms_error_px;
  result->reason = fmt::format("relocalised against keyframe {} with {} of {} matches",
                               reloc.keyframe_id, reloc.num_inliers, reloc.num_matches);
  prev_num_mapped = static_cast<int>(reloc.uv_px.size());
  // A keyframe here gives the new tracks a first view to be triangulated from.
  const KeyframeId id = InsertKeyframe(t_ns, image, result->T_map_cam);
  result->is_keyframe = true;
  HandOver(id, result);
  result->timings.relocalise_ms = MsSince(start);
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

void SlamSystem::SaveMap(std::ostream& out) const {
  impl_->Flush();
  std::lock_guard<std::mutex> lock(impl_->map_mutex);
  Map copy = impl_->map;
  copy.PurgeFalsePoints();
  WriteMap(copy, {impl_->camera->width(), impl_->camera->height()}, out);
}

void SlamSystem::LoadMap(std::istream& in) {
  Map loaded;
  const MapFileHeader header = ReadMap(in, "slam map", &loaded);
  if (header.camera_width != impl_->camera->width() ||
      header.camera_height != impl_->camera->height()) {
    throw InputError("slam map", 0,
                     fmt::format("the map was made with a {}x{} camera, this camera is {}x{}",
                                 header.camera_width, header.camera_height, impl_->camera->width(),
                                 impl_->camera->height()));
  }
  if (loaded.keyframes.empty()) throw InputError("slam map", 0, "the map has no keyframes");
  impl_->Flush();
  features::TrackId max_track_id = 0;
  for (const auto& [id, kf] : loaded.keyframes) {
    for (const KeyframeObservation& obs : kf.observations) {
      max_track_id = std::max(max_track_id, obs.track_id);
    }
  }
  {
    std::lock_guard<std::mutex> lock(impl_->map_mutex);
    impl_->map = std::move(loaded);
    impl_->map.new_track_points.clear();
  }
  impl_->tracks.ReserveIdsAbove(max_track_id);
  impl_->RecomputeBaselines();
  impl_->tracks.Clear();
  impl_->initializer.Reset();
  impl_->ResetTrackingState();
  impl_->map_loaded = true;
  impl_->maps_started = 1;
  impl_->lost_usable_s = 0.0;
  impl_->state = TrackingState::kLost;
}

}  // namespace mavis::slam
