#include "mavis/coslam/co_slam_system.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_set>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/coslam/camera_pose_estimator.h"
#include "mavis/coslam/internal/map_merge.h"
#include "mavis/coslam/internal/system_state.h"

namespace mavis::coslam {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string Where(Timestamp t_ns) { return fmt::format("coslam step at t = {} ns", t_ns); }

void CheckFeatures(Timestamp t_ns, int camera, const CameraFeatures& f) {
  if (!f.has_data) return;
  const std::string where = Where(t_ns);
  if (f.uv_px.size() != f.track_ids.size()) {
    throw InputError(where, 0,
                     fmt::format("camera {}: {} track ids but {} pixels", camera,
                                 f.track_ids.size(), f.uv_px.size()));
  }
  if (!f.descriptors.empty() && (f.descriptors.rows != f.size() || f.descriptors.type() != CV_8U ||
                                 f.descriptors.cols != 32)) {
    throw InputError(where, 0,
                     fmt::format("camera {}: descriptors must be {} x 32 CV_8U, got {} x {}",
                                 camera, f.size(), f.descriptors.rows, f.descriptors.cols));
  }
  if (!f.descriptor_valid.empty() && static_cast<int>(f.descriptor_valid.size()) != f.size()) {
    throw InputError(where, 0,
                     fmt::format("camera {}: {} descriptor flags for {} features", camera,
                                 f.descriptor_valid.size(), f.size()));
  }
  std::unordered_set<FeatureTrackId> ids;
  for (int i = 0; i < f.size(); ++i) {
    if (f.track_ids[i] == 0 || !ids.insert(f.track_ids[i]).second) {
      throw InputError(
          where, 0, fmt::format("camera {}: track id {} is 0 or repeated", camera, f.track_ids[i]));
    }
    if (!f.uv_px[i].allFinite()) {
      throw InputError(where, 0, fmt::format("camera {}: feature {} is not finite", camera, i));
    }
  }
}

// Overlap evidence for the grouping: shared current points and the convex hull of the shared
// points over the image (the smaller of the two cameras' ratios).
CameraOverlap Overlap(const internal::SystemState& s) {
  const int n = s.num_cameras();
  CameraOverlap o;
  o.shared_points = Eigen::MatrixXi::Zero(n, n);
  o.area_ratio = Eigen::MatrixXd::Zero(n, n);
  for (const internal::CameraSlot& c : s.cameras)
    o.p_world_cam.push_back(c.T_world_cam.translation());
  std::vector<std::vector<std::vector<cv::Point2f>>> shared(
      n, std::vector<std::vector<cv::Point2f>>(n));
  for (const auto& [id, p] : s.points) {
    if (p.machine.state() == MapPointState::kFalse) continue;
    for (std::size_t a = 0; a < p.seen_cameras.size(); ++a) {
      for (std::size_t b = 0; b < p.seen_cameras.size(); ++b) {
        if (a == b) continue;
        const int ca = p.seen_cameras[a], cb = p.seen_cameras[b];
        shared[ca][cb].emplace_back(static_cast<float>(p.seen_uv[a].x()),
                                    static_cast<float>(p.seen_uv[a].y()));
      }
    }
  }
  const auto hull_ratio = [&](int a, int b) {
    const std::vector<cv::Point2f>& pts = shared[a][b];
    if (pts.size() < 3) return 0.0;
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    const double image =
        static_cast<double>(s.cameras[a].model->width()) * s.cameras[a].model->height();
    return std::clamp(cv::contourArea(hull) / image, 0.0, 1.0);
  };
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const int count = static_cast<int>(shared[a][b].size());
      o.shared_points(a, b) = o.shared_points(b, a) = count;
      const double r = std::min(hull_ratio(a, b), hull_ratio(b, a));
      o.area_ratio(a, b) = o.area_ratio(b, a) = r;
    }
  }
  return o;
}

}  // namespace

std::string_view ToString(CameraState state) {
  switch (state) {
    case CameraState::kInitialising:
      return "initialising";
    case CameraState::kTracking:
      return "tracking";
    case CameraState::kLost:
      return "lost";
  }
  return "?";
}

CoSlamSystem::CoSlamSystem(std::vector<std::shared_ptr<const CameraModel>> cameras,
                           const CoSlamOptions& options,
                           const ImageFrontEndOptions& front_end_options,
                           const MapMergeOptions& merge_options)
    : state_(std::make_unique<internal::SystemState>(options)),
      merger_(std::make_unique<internal::MapMerger>(merge_options)),
      front_end_(std::max<int>(1, static_cast<int>(cameras.size())), front_end_options) {
  options.Check();
  if (cameras.size() < 2 || cameras.size() > 4) {
    throw InvalidOptions(fmt::format("coslam needs 2 to 4 cameras, got {}", cameras.size()));
  }
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i] == nullptr) throw InvalidOptions(fmt::format("camera {} is null", i));
    internal::CameraSlot slot;
    slot.model = cameras[i];
    slot.focal_px = MeanFocalPx(*cameras[i]);
    state_->cameras.push_back(std::move(slot));
  }
  for (const internal::CameraSlot& c : state_->cameras)
    state_->camera_ptrs.push_back(c.model.get());
}

CoSlamSystem::~CoSlamSystem() = default;

int CoSlamSystem::num_cameras() const { return state_->num_cameras(); }
const CoSlamOptions& CoSlamSystem::options() const { return state_->options; }

void CoSlamSystem::SetKnownStartPoses(std::span<const std::optional<SE3d>> T_world_cam) {
  if (state_->frame >= 0) {
    throw InputError("known start poses", 0, "must be set before the first step");
  }
  if (static_cast<int>(T_world_cam.size()) != num_cameras()) {
    throw InputError("known start poses", 0,
                     fmt::format("{} poses for {} cameras", T_world_cam.size(), num_cameras()));
  }
  for (int i = 0; i < num_cameras(); ++i) state_->cameras[i].start_pose = T_world_cam[i];
}

CoSlamStep CoSlamSystem::ProcessImages(Timestamp t_ns, std::span<const cv::Mat> images,
                                       std::span<const std::optional<SE3d>> known_T_world_cam) {
  const Clock::time_point t0 = Clock::now();
  if (static_cast<int>(images.size()) != num_cameras()) {
    throw InputError(Where(t_ns), 0,
                     fmt::format("{} images for {} cameras", images.size(), num_cameras()));
  }
  for (int c = 0; c < num_cameras(); ++c) {
    const cv::Mat& im = images[c];
    if (im.empty()) continue;
    const CameraModel& m = *state_->cameras[c].model;
    if (im.type() != CV_8UC1) {
      throw InputError(Where(t_ns), 0,
                       fmt::format("camera {}: image type {} channels {}: need 8-bit grey", c,
                                   im.depth(), im.channels()));
    }
    if (im.cols != m.width() || im.rows != m.height()) {
      throw InputError(Where(t_ns), 0,
                       fmt::format("camera {}: image is {}x{}, the camera is {}x{}", c, im.cols,
                                   im.rows, m.width(), m.height()));
    }
  }
  if (state_->has_time && t_ns <= state_->t_ns) {
    throw InputError(Where(t_ns), 0,
                     fmt::format("time is not after the previous step's {} ns", state_->t_ns));
  }
  std::vector<CameraFeatures> features;
  for (int c = 0; c < num_cameras(); ++c) features.push_back(front_end_.Process(c, images[c]));
  const double front_end_ms = MsSince(t0);
  CoSlamStep step = ProcessFeatures(t_ns, features, known_T_world_cam);
  step.timings.front_end_ms = front_end_ms;
  step.timings.total_ms += front_end_ms;
  return step;
}

CoSlamStep CoSlamSystem::ProcessFeatures(Timestamp t_ns, std::span<const CameraFeatures> features,
                                         std::span<const std::optional<SE3d>> known_T_world_cam) {
  const Clock::time_point t_start = Clock::now();
  internal::SystemState& s = *state_;
  if (static_cast<int>(features.size()) != num_cameras()) {
    throw InputError(Where(t_ns), 0,
                     fmt::format("{} feature sets for {} cameras", features.size(), num_cameras()));
  }
  if (s.has_time && t_ns <= s.t_ns) {
    throw InputError(Where(t_ns), 0,
                     fmt::format("time is not after the previous step's {} ns", s.t_ns));
  }
  for (int c = 0; c < num_cameras(); ++c) CheckFeatures(t_ns, c, features[c]);
  if (!known_T_world_cam.empty() && static_cast<int>(known_T_world_cam.size()) != num_cameras()) {
    throw InputError(
        Where(t_ns), 0,
        fmt::format("{} known poses for {} cameras", known_T_world_cam.size(), num_cameras()));
  }
  s.t_ns = t_ns;
  s.has_time = true;
  ++s.frame;

  CoSlamStep step;
  step.t_ns = t_ns;
  step.frame = s.frame;

  // Ingest: current features, their rays, and the track records they continue.
  for (int c = 0; c < num_cameras(); ++c) {
    internal::CameraSlot& cam = s.cameras[c];
    cam.health = {};
    cam.has_data = features[c].has_data;
    cam.known_pose = !known_T_world_cam.empty() ? known_T_world_cam[c]
                     : s.frame == 0             ? cam.start_pose
                                                : std::nullopt;
    if (!cam.has_data) {
      ++cam.frames_without_data;
      cam.pose_valid = false;
      cam.features = {};
      cam.health.frames_without_data = cam.frames_without_data;
      if (cam.frames_without_data > s.options.max_missing_frames) {
        if (cam.state == CameraState::kTracking) cam.state = CameraState::kLost;
        cam.has_previous = false;
        cam.reason = fmt::format("no data for {} steps", cam.frames_without_data);
      }
      continue;
    }
    cam.frames_without_data = 0;
    cam.features = features[c];
    const int n = cam.features.size();
    cam.xn.assign(n, Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
    cam.xn_ok.assign(n, 0);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d ray;
      if (cam.model->Unproject(cam.features.uv_px[i], &ray) && ray.z() > 0.0) {
        cam.xn[i] = ray.head<2>() / ray.z();
        cam.xn_ok[i] = 1;
      }
    }
    std::unordered_map<FeatureTrackId, internal::TrackRecord> live;
    live.reserve(n);
    for (int i = 0; i < n; ++i) {
      auto it = cam.tracks.find(cam.features.track_ids[i]);
      internal::TrackRecord r =
          it == cam.tracks.end() ? internal::TrackRecord{} : std::move(it->second);
      r.feature_index = i;
      live.emplace(cam.features.track_ids[i], std::move(r));
    }
    cam.tracks = std::move(live);
    cam.health.num_features = n;
  }

  if (!s.initialised) {
    const Clock::time_point t0 = Clock::now();
    std::string reason;
    s.initialised = internal::TryInitialise(&s, &reason);
    step.timings.initialise_ms = MsSince(t0);
    if (!s.initialised) step.reason = reason;
    if (s.initialised) s.initial_frame = s.frame;
    if (s.initialised && s.options.grouping.max_distance_ratio > 0.0) {
      // CoSLAM's m_initCamTranslation: the mean distance of the initialised cameras.
      double sum = 0.0;
      int pairs = 0;
      for (int a = 0; a < num_cameras(); ++a) {
        for (int b = a + 1; b < num_cameras(); ++b) {
          if (!s.cameras[a].pose_valid || !s.cameras[b].pose_valid) continue;
          sum += (s.cameras[a].T_world_cam.translation() - s.cameras[b].T_world_cam.translation())
                     .norm();
          ++pairs;
        }
      }
      if (pairs > 0 && sum > 0.0) s.grouper.set_initial_mean_distance(sum / pairs);
    }
  }
  step.initialised = s.initialised;

  if (s.initialised) {
    Clock::time_point t0 = Clock::now();
    internal::EstimatePoses(&s);
    internal::RecordObservations(&s);
    step.timings.pose_ms = MsSince(t0);

    t0 = Clock::now();
    internal::ClassifyPoints(&s, &step.map);
    step.timings.classify_ms = MsSince(t0);

    merger_->Observe(s);
    t0 = Clock::now();
    CameraOverlap overlap = Overlap(s);
    merger_->AddEvidence(s, &overlap);
    const CameraGroupingResult previous_groups = s.groups;
    s.groups = s.grouper.Update(s.frame, overlap);
    for (const GroupEvent& e : s.groups.events) {
      if (e.kind == GroupEvent::Kind::kMerge) s.last_merge_frame = s.frame;
    }
    step.timings.grouping_ms = MsSince(t0);
    t0 = Clock::now();
    step.map_merges = merger_->OnGroups(&s, previous_groups);
    step.timings.map_merge_ms = MsSince(t0);

    t0 = Clock::now();
    internal::EstimateInterCameraPoses(&s);
    step.timings.pose_ms += MsSince(t0);

    if (s.frame % s.options.mapping_interval == 0) {
      t0 = Clock::now();
      internal::MapNewPoints(&s, &step.map);
      step.timings.mapping_ms = MsSince(t0);
    }

    // The step's static inlier observations for bundle adjustment.
    internal::FrameRecord rec;
    rec.frame = s.frame;
    for (const internal::CameraSlot& cam : s.cameras) {
      rec.pose_valid.push_back(cam.pose_valid && cam.has_data ? 1 : 0);
      rec.T_world_cam.push_back(cam.T_world_cam);
      std::vector<std::pair<PointId, Eigen::Vector2d>> obs;
      if (cam.pose_valid && cam.has_data) {
        for (const auto& [id, fi] : cam.static_inliers) {
          if (cam.xn_ok[fi]) obs.emplace_back(id, cam.xn[fi]);
        }
      }
      rec.observations.push_back(std::move(obs));
    }
    internal::AddFrameRecord(&s, std::move(rec));
    if (s.options.ba_interval > 0 && s.frame % s.options.ba_interval == 0) {
      t0 = Clock::now();
      const std::optional<BundleReport> ba = internal::RunBundleAdjustment(&s);
      step.timings.ba_ms = MsSince(t0);
      if (ba && ba->success) {
        step.ba_ran = true;
        step.ba_final_rms_px = ba->final_rms_px;
      }
    }

    // Target from the certain dynamic points; those outside its gate are false.
    t0 = Clock::now();
    std::vector<PointId> ids;
    std::vector<Eigen::Vector3d> positions, viewpoints;
    for (const auto& [id, p] : s.points) {
      if (p.machine.state() != MapPointState::kDynamic || !p.dynamic_now) continue;
      ids.push_back(id);
      positions.push_back(p.estimate.p_world);
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (int c : p.seen_cameras) centre += s.cameras[c].T_world_cam.translation();
      viewpoints.push_back(centre / static_cast<double>(p.seen_cameras.size()));
    }
    step.target = s.target.Update(t_ns, positions, viewpoints);
    std::unordered_set<PointId> rejected;
    for (int k : step.target.rejected_indices) rejected.insert(ids[k]);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (rejected.contains(ids[k])) continue;
      const internal::MapPoint& p = s.points.at(ids[k]);
      step.dynamic_points.push_back(
          {ids[k], p.estimate.p_world, p.estimate.covariance, p.num_cameras_now});
    }
    for (PointId id : rejected) s.points.erase(id);
    if (!rejected.empty()) s.DropDanglingAssociations();
    step.map.num_false_removed += static_cast<int>(rejected.size());
    step.timings.target_ms = MsSince(t0);
  }

  // Outputs.
  for (auto& [id, p] : s.points) {
    switch (p.machine.state()) {
      case MapPointState::kStatic:
        ++step.map.num_static;
        break;
      case MapPointState::kDynamic:
        ++step.map.num_dynamic;
        for (int c : p.seen_cameras) ++s.cameras[c].health.num_dynamic;
        break;
      case MapPointState::kUncertain:
        ++step.map.num_uncertain;
        break;
      case MapPointState::kFalse:
        break;
    }
  }
  for (int c = 0; c < num_cameras(); ++c) {
    internal::CameraSlot& cam = s.cameras[c];
    CameraResult r;
    r.state = cam.state;
    r.reason = cam.state == CameraState::kTracking && cam.pose_valid ? "" : cam.reason;
    r.has_data = cam.has_data;
    r.pose_valid = cam.pose_valid && cam.has_data;
    r.T_world_cam = cam.T_world_cam;
    r.covariance = cam.covariance;
    r.group_id = s.groups.group_of_camera.empty() ? -1 : s.groups.group_of_camera[c];
    r.health = cam.health;
    step.cameras.push_back(std::move(r));
  }
  step.groups = s.groups.groups;
  step.group_events = s.groups.events;
  step.timings.total_ms = MsSince(t_start);
  return step;
}

std::vector<MapPointSummary> CoSlamSystem::MapPoints() const {
  std::vector<MapPointSummary> out;
  out.reserve(state_->points.size());
  std::unordered_map<PointId, int> index;
  for (const auto& [id, p] : state_->points) {
    index[id] = static_cast<int>(out.size());
    out.push_back({id,
                   p.estimate.p_world,
                   p.estimate.covariance,
                   p.machine.state(),
                   p.birth_frame,
                   p.last_seen_frame,
                   {}});
  }
  for (int c = 0; c < num_cameras(); ++c) {
    const internal::CameraSlot& cam = state_->cameras[c];
    if (!cam.has_data) continue;
    for (const auto& [track_id, r] : cam.tracks) {
      auto it = index.find(r.point);
      if (it != index.end()) out[it->second].tracks_now.emplace_back(c, track_id);
    }
  }
  return out;
}

}  // namespace mavis::coslam
