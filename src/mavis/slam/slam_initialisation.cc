// SlamSystem: initialisation from two keyframes (the candidates and model selection are in
// internal/initializer.cc) and the initial map.

#include <array>
#include <optional>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/geometry/triangulation.h"
#include "mavis/slam/internal/slam_system_impl.h"

namespace mavis::slam {

using internal::Clock;
using internal::kBaselineHistory;
using internal::MsSince;

void SlamSystem::Impl::Initialise(Timestamp t_ns, const cv::Mat& image, FrameResult* result) {
  auto start = Clock::now();
  // No motion model before the map: the rotation measured in the images starts KLT.
  std::vector<Eigen::Vector2d> predicted;
  std::optional<Eigen::Matrix3d> warp;
  if (const std::optional<SO3d> R = MeasureRotation(SO3d())) {
    warp = DerotationWarp(*R);
    for (const internal::Track& t : tracks.tracks()) {
      Eigen::Vector2d uv;
      const Eigen::Vector3d p_cam = *R * Eigen::Vector3d(t.xn.x(), t.xn.y(), 1.0);
      predicted.push_back(camera->Project(p_cam, &uv) && camera->InImage(uv) ? uv : t.uv_px);
    }
  }
  tracks.Advance(image, predicted, warp ? &*warp : nullptr);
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

}  // namespace mavis::slam
