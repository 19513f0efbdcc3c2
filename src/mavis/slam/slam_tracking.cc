// SlamSystem: tracking against the map: motion prediction, KLT, robust pose, re-finding dropped
// points and the keyframe decision.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/geometry/pose_optimizer.h"
#include "mavis/slam/internal/slam_system_impl.h"

namespace mavis::slam {

using internal::Clock;
using internal::kBaselineHistory;
using internal::MsSince;

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
}  // namespace

SE3d SlamSystem::Impl::PredictPose(Timestamp t_ns) const {
  if (num_poses < 2 || t_prev_ns <= t_prev2_ns) return T_cam_map_prev;
  const SE3d delta = T_cam_map_prev * T_cam_map_prev2.inverse();
  const double ratio = static_cast<double>(t_ns - t_prev_ns) / (t_prev_ns - t_prev2_ns);
  return SE3d::Exp(delta.Log() * std::min(ratio, 3.0)) * T_cam_map_prev;
}

std::optional<SO3d> SlamSystem::Impl::MeasureRotation(const SO3d& R_guess) const {
  if (!options.align_rotation || !small_prev.usable || !small_cur.usable) return std::nullopt;
  std::vector<SO3d> guesses = {R_guess};
  if (R_guess.angle() > 1e-3) guesses.push_back(SO3d());
  const internal::RotationAlignment a = aligner.Align(small_prev, small_cur, guesses);
  if (!a.ok || a.rms >= a.rms_start) return std::nullopt;
  const double correction_deg = (a.R_cur_prev * R_guess.inverse()).angle() * kRadToDeg;
  spdlog::debug("slam: rotation guess {:.1f} deg, measured {:.1f} deg (rms {:.1f} from {:.1f})",
                R_guess.angle() * kRadToDeg, a.R_cur_prev.angle() * kRadToDeg, a.rms, a.rms_start);
  if (correction_deg <= options.align_min_correction_deg) return std::nullopt;
  return a.R_cur_prev;
}

std::optional<Eigen::Matrix3d> SlamSystem::Impl::DerotationWarp(const SO3d& R_cur_prev) const {
  if (R_cur_prev.angle() * kRadToDeg <= options.derotate_min_angle_deg) return std::nullopt;
  return aligner.Homography(R_cur_prev);
}

void SlamSystem::Impl::SetPose(Timestamp t_ns, const SE3d& T_cam_map) {
  T_cam_map_prev2 = T_cam_map_prev;
  t_prev2_ns = t_prev_ns;
  T_cam_map_prev = T_cam_map;
  t_prev_ns = t_ns;
  ++num_poses;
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
  SE3d T_pred = PredictPose(t_ns);
  SO3d R_delta = T_pred.rotation() * T_cam_map_prev.rotation().inverse();
  if (const std::optional<SO3d> R_measured = MeasureRotation(R_delta)) {
    // The predicted camera centre, turned by the measured rotation.
    const Eigen::Vector3d c_map = T_pred.inverse().translation();
    const SO3d R_cam_map = *R_measured * T_cam_map_prev.rotation();
    T_pred = SE3d(R_cam_map, -(R_cam_map * c_map));
    R_delta = *R_measured;
  }
  const std::optional<Eigen::Matrix3d> warp = DerotationWarp(R_delta);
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
  tracks.Advance(image, predicted, warp ? &*warp : nullptr);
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
    RescueOrLose(t_ns, image, T_pred,
                 fmt::format("only {} of {} mapped tracks in view survived ({:.0f} % < {:.0f} %)",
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
    RescueOrLose(t_ns, image, T_pred, fmt::format("pose optimisation failed: {}", pose.message),
                 result);
    return;
  }
  if (outlier_ratio > options.max_outlier_ratio) {
    RescueOrLose(t_ns, image, T_pred,
                 fmt::format("{:.0f} % of {} mapped tracks are pose outliers (> {:.0f} %)",
                             100.0 * outlier_ratio, num_mapped, 100.0 * options.max_outlier_ratio),
                 result);
    return;
  }
  if (pose.num_inliers < options.min_pose_inliers) {
    RescueOrLose(
        t_ns, image, T_pred,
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

void SlamSystem::Impl::RescueOrLose(Timestamp t_ns, const cv::Mat& image, const SE3d& T_pred,
                                    const std::string& reason, FrameResult* result) {
  if (options.rescue_by_projection && RescueByProjection(t_ns, image, T_pred, reason, result)) {
    return;
  }
  DeclareLost(reason, result);
}

bool SlamSystem::Impl::RescueByProjection(Timestamp t_ns, const cv::Mat& image, const SE3d& T_pred,
                                          const std::string& reason, FrameResult* result) {
  const auto start = Clock::now();
  internal::RefindCandidates candidates;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    candidates = refinder.Collect(map, {});
  }
  if (static_cast<int>(candidates.point_ids.size()) < options.rescue_min_inliers) return false;
  const std::vector<internal::RefoundPoint> found =
      refinder.Match(candidates, T_pred, image, {}, options.rescue_radius_px);
  result->timings.refind_ms = MsSince(start);
  if (static_cast<int>(found.size()) < options.rescue_min_inliers) {
    spdlog::debug("slam: rescue by projection: {} candidates, {} matches",
                  candidates.point_ids.size(), found.size());
    return false;
  }
  std::unordered_map<MapPointId, Eigen::Vector3d> position_of;
  for (size_t i = 0; i < candidates.point_ids.size(); ++i) {
    position_of[candidates.point_ids[i]] = candidates.points_map[i];
  }
  // The pose from the matched corners (the projections are where the prediction put them).
  std::vector<PoseObservation> obs;
  std::vector<const internal::RefoundPoint*> obs_found;
  for (const internal::RefoundPoint& f : found) {
    Eigen::Vector3d ray;
    if (!camera->Unproject(f.corner_uv_px, &ray) || ray.z() <= 0.0) continue;
    PoseObservation o;
    o.x_normalized = ray.head<2>() / ray.z();
    o.point_world = position_of[f.point_id];
    obs.push_back(o);
    obs_found.push_back(&f);
  }
  PoseOptimizerOptions po;
  po.focal_px = focal_px;
  po.huber_px = options.pose_huber_px;
  po.outlier_px = options.small_reprojection_error_px;
  po.outlier_rounds = 3;
  po.max_iterations = 15;
  po.min_inliers = options.rescue_min_inliers;
  const PoseOptimizerResult pose = OptimizePose(T_pred, obs, po);
  result->timings.refind_ms = MsSince(start);
  spdlog::debug("slam: rescue by projection: {} candidates, {} matches, {} pose inliers",
                candidates.point_ids.size(), found.size(), pose.num_inliers);
  if (!pose.success || pose.num_inliers < options.rescue_min_inliers) return false;
  tracks.Clear();
  int seeded = 0;
  for (size_t k = 0; k < obs.size(); ++k) {
    if (pose.errors_px[k] > options.small_reprojection_error_px) continue;
    seeded += tracks.Seed(obs_found[k]->corner_uv_px, obs_found[k]->point_id) ? 1 : 0;
  }
  tracks.Detect(image);
  frames_since_detect = 0;
  // The motion model goes on: the frame is tracked, only its KLT tracks are new.
  SetPose(t_ns, pose.T_cam_world);
  prev_num_mapped = seeded;
  state = TrackingState::kTracking;
  result->state = TrackingState::kTracking;
  result->pose_valid = true;
  result->T_map_cam = pose.T_cam_world.inverse();
  result->health.num_inliers = pose.num_inliers;
  result->health.num_mapped_tracks = seeded;
  result->health.reprojection_rms_px = pose.rms_error_px;
  result->reason = fmt::format("re-found {} map points by projection ({} pose inliers) after: {}",
                               found.size(), pose.num_inliers, reason);
  return true;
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

}  // namespace mavis::slam
