// Bundle adjustment over the recent steps of all cameras (CoSLAM's requestForBA, every
// ba_interval steps, in the step or on a worker thread) and the inter-camera pose estimation over
// shared dynamic points (CoSLAM's InterCamPoseEstimator, which its main loop leaves commented out).

#include <algorithm>
#include <future>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "mavis/coslam/internal/system_state.h"
#include "mavis/geometry/bundle_adjustment.h"

namespace mavis::coslam::internal {
namespace {

double MeanFocal(const SystemState& s) {
  double sum = 0.0;
  for (const CameraSlot& c : s.cameras) sum += c.focal_px;
  return sum / s.num_cameras();
}

bool Unproject(const CameraSlot& cam, const Eigen::Vector2d& uv, Eigen::Vector2d* xn) {
  Eigen::Vector3d ray;
  if (!cam.model->Unproject(uv, &ray)) return false;
  *xn = ray.head<2>() / ray.z();
  return true;
}

// Median depth of the points camera c observes in the record (0: none in front).
double MedianDepth(const SystemState& s, const FrameRecord& r, int c) {
  const SE3d T_cam_world = r.T_world_cam[c].inverse();
  std::vector<double> depths;
  for (const auto& [id, xn] : r.observations[c]) {
    auto it = s.points.find(id);
    if (it == s.points.end()) continue;
    const double z = (T_cam_world * it->second.estimate.p_world).z();
    if (z > 0.0) depths.push_back(z);
  }
  if (depths.empty()) return 0.0;
  auto mid = depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2);
  std::nth_element(depths.begin(), mid, depths.end());
  return *mid;
}

// A keyframe: a record with a camera posed now that was not posed at the last keyframe (or
// there is none yet), has moved keyframe_min_baseline_ratio of its median depth, or has turned
// keyframe_min_rotation_deg since then.
bool IsKeyframe(const SystemState& s, const FrameRecord& r) {
  const CoSlamOptions& o = s.options;
  const FrameRecord* last = nullptr;
  for (auto it = s.records.rbegin(); it != s.records.rend(); ++it) {
    if (it->keyframe) {
      last = &*it;
      break;
    }
  }
  for (int c = 0; c < s.num_cameras(); ++c) {
    if (!r.pose_valid[c]) continue;
    if (last == nullptr || !last->pose_valid[c]) return true;
    const SE3d delta = last->T_world_cam[c].inverse() * r.T_world_cam[c];
    if (delta.rotation().angle() >= o.keyframe_min_rotation_deg * std::numbers::pi / 180.0)
      return true;
    const double depth = MedianDepth(s, r, c);
    if (depth > 0.0 && delta.translation().norm() >= o.keyframe_min_baseline_ratio * depth) {
      return true;
    }
  }
  return false;
}

// The window: every posed camera of the records and the static points seen twice or more in
// them. *pose_keys gets (record frame, camera) per pose, *point_ids the points.
bool BuildWindow(const SystemState& s, BundleProblem* problem,
                 std::vector<std::pair<std::int64_t, int>>* pose_keys,
                 std::vector<PointId>* point_ids) {
  const CoSlamOptions& o = s.options;
  const int n = static_cast<int>(s.records.size());
  if (n < 2) return false;
  // The oldest records hold the gauge: the older keyframes when the window has any, else the
  // oldest step; one posed camera in the oldest record does not fix the scale, so then one more
  // record is held.
  int num_fixed_records = n > o.ba_window ? std::min(o.ba_fixed_keyframes, n - o.ba_window) : 1;
  {
    const FrameRecord& r0 = s.records.front();
    if (std::count(r0.pose_valid.begin(), r0.pose_valid.end(), 1) < 2) ++num_fixed_records;
  }
  num_fixed_records = std::min(num_fixed_records, n - 1);
  // The initial step's relative pose came from two views (an essential matrix over the small
  // overlap the cameras start with): while it is the oldest record, only its first camera is
  // held, the others keep their centres (a prior) and turn freely, so that the later views can
  // correct it; the centres keep the known start poses' scale.
  const bool free_initial_rotations =
      s.records.front().frame == s.initial_frame && !s.initial_relative_pose_known;
  if (free_initial_rotations) num_fixed_records = 1;
  int first_posed_camera = -1;
  for (int c = 0; c < s.num_cameras() && first_posed_camera < 0; ++c) {
    if (s.records.front().pose_valid[c]) first_posed_camera = c;
  }
  std::map<PointId, int> point_index;
  std::map<PointId, int> observation_count;
  for (int ri = 0; ri < n; ++ri) {
    for (int c = 0; c < s.num_cameras(); ++c) {
      for (const auto& [id, xn] : s.records[ri].observations[c]) ++observation_count[id];
    }
  }
  for (int ri = 0; ri < n; ++ri) {
    const FrameRecord& r = s.records[ri];
    for (int c = 0; c < s.num_cameras(); ++c) {
      if (!r.pose_valid[c]) continue;
      const int pi = static_cast<int>(problem->T_cam_world.size());
      pose_keys->emplace_back(r.frame, c);
      problem->T_cam_world.push_back(r.T_world_cam[c].inverse());
      if (free_initial_rotations && ri == 0 && c != first_posed_camera) {
        problem->pose_fixed.push_back(0);
        const double spread =
            (r.T_world_cam[c].translation() - r.T_world_cam[first_posed_camera].translation())
                .norm();
        problem->pose_priors.push_back(
            {pi, problem->T_cam_world.back(), 1e-3 * std::max(spread, 1e-6), 1.0});
      } else {
        problem->pose_fixed.push_back(ri < num_fixed_records ? 1 : 0);
      }
      for (const auto& [id, xn] : r.observations[c]) {
        auto found = s.points.find(id);
        if (found == s.points.end() || found->second.machine.state() != MapPointState::kStatic) {
          continue;
        }
        if (observation_count[id] < 2) continue;
        auto [it, inserted] = point_index.emplace(id, static_cast<int>(point_ids->size()));
        if (inserted) {
          point_ids->push_back(id);
          problem->points_world.push_back(found->second.estimate.p_world);
        }
        problem->observations.push_back({pi, it->second, xn, 1.0});
      }
    }
  }
  return !problem->observations.empty() && !point_ids->empty();
}

BundleOptions SolverOptions(const SystemState& s) {
  BundleOptions bo;
  bo.focal_px = MeanFocal(s);
  bo.huber_px = s.options.ba_huber_px;
  bo.max_iterations = s.options.ba_max_iterations;
  bo.fix_gauge_if_free = true;
  return bo;
}

// The solve, then, with ba_outlier_px > 0, the same solve again without the observations the
// first one left above ba_outlier_px (a KLT track that slid along an edge, a corner at an
// occlusion boundary: under the Huber loss they still pull). *outliers gets the indices, into
// the input's observations, of those removed; the report is the second solve's.
BundleReport SolveWindow(BundleProblem* problem, const BundleOptions& bo, double outlier_px,
                         std::vector<int>* outliers) {
  outliers->clear();
  BundleReport report = AdjustBundle(problem, bo);
  if (!report.success || outlier_px <= 0.0) return report;
  std::vector<BundleObservation> kept;
  kept.reserve(problem->observations.size());
  for (std::size_t k = 0; k < problem->observations.size(); ++k) {
    if (report.errors_px[k] > outlier_px) {
      outliers->push_back(static_cast<int>(k));
    } else {
      kept.push_back(problem->observations[k]);
    }
  }
  if (outliers->empty()) return report;
  std::vector<BundleObservation> all = std::move(problem->observations);
  problem->observations = std::move(kept);
  // From the first solve's result: a few iterations settle what the outliers had pulled.
  BundleOptions again = bo;
  again.max_iterations = std::min(bo.max_iterations, 5);
  BundleReport second = AdjustBundle(problem, again);
  problem->observations = std::move(all);
  if (!second.success) {
    outliers->clear();
    return report;
  }
  second.initial_rms_px = report.initial_rms_px;
  return second;
}

FrameRecord* FindRecord(SystemState* s, std::int64_t frame) {
  for (FrameRecord& r : s->records) {
    if (r.frame == frame) return &r;
  }
  return nullptr;
}

// Drops the outlier observations of a solve from the records, so that later windows do not
// see them again. A point that is an outlier in half or more of its observations is erased (a
// wrong association, or a point on something that moves); a camera's track whose newest
// observation (at frame `newest`, the window's last) is an outlier lets go of its point (a KLT
// track that slid off it).
void RemoveObservations(SystemState* s, const BundleProblem& problem,
                        const std::vector<std::pair<std::int64_t, int>>& pose_keys,
                        const std::vector<PointId>& point_ids, const std::vector<int>& outliers,
                        std::int64_t newest) {
  if (outliers.empty()) return;
  std::vector<int> total(point_ids.size(), 0), bad(point_ids.size(), 0);
  for (const BundleObservation& ob : problem.observations) ++total[ob.point_index];
  for (int k : outliers) {
    const BundleObservation& ob = problem.observations[k];
    ++bad[ob.point_index];
    const auto [frame, c] = pose_keys[ob.pose_index];
    const PointId id = point_ids[ob.point_index];
    if (FrameRecord* r = FindRecord(s, frame)) {
      auto& obs = r->observations[c];
      obs.erase(
          std::remove_if(obs.begin(), obs.end(), [&](const auto& o) { return o.first == id; }),
          obs.end());
    }
    if (frame == newest) {
      for (auto& [track_id, track] : s->cameras[c].tracks) {
        if (track.point == id && track.feature_index >= 0) track.point = kInvalidPointId;
      }
    }
  }
  bool erased = false;
  for (std::size_t i = 0; i < point_ids.size(); ++i) {
    if (bad[i] > 0 && 2 * bad[i] >= total[i] && s->points.contains(point_ids[i])) {
      s->points.erase(point_ids[i]);
      erased = true;
    }
  }
  if (erased) s->DropDanglingAssociations();
}

// Poses of the window's (frame, camera) as solved, and per camera the correction of its newest
// pose there (T_new = D T_old).
struct Solution {
  std::map<std::pair<std::int64_t, int>, SE3d> T_world_cam;
  std::vector<std::int64_t> newest;
  std::vector<SE3d> correction;
};

// An observation history's poses follow the solve: those of the window take the solved pose,
// later ones (tracked since the copy, on a worker's solve) move with their camera's correction.
// The dynamic-point check and the triangulations read these poses: left as they were, a
// camera's history would jump at every bundle adjustment and its static points would fail the
// epipolar test.
void MoveHistory(const Solution& sol, std::int64_t start_frame,
                 std::deque<TrackObservation>* history) {
  for (TrackObservation& obs : *history) {
    auto it = sol.T_world_cam.find({obs.frame, obs.camera_index});
    if (it != sol.T_world_cam.end()) {
      obs.T_world_cam = it->second;
    } else if (obs.frame > start_frame && sol.newest[obs.camera_index] >= 0) {
      obs.T_world_cam = sol.correction[obs.camera_index] * obs.T_world_cam;
    }
  }
}

// Applies a solve of the window copied at step start_frame to the state as it is now. The
// window's records take the solved poses. Every camera's later poses (the records after the
// copy, its current and previous pose) were tracked against the uncorrected map: they move with
// the correction of the camera's newest pose in the window, as a solve within the step would
// have moved them before they were tracked. A point moves by its solved change (p_solved -
// p_copied), so that what the pose stage's refinement added since the copy stays; points erased
// or no longer static since are left alone. Synchronously start_frame is the current step and
// this is the plain update.
void ApplySolution(SystemState* s, const BundleProblem& problem,
                   const std::vector<std::pair<std::int64_t, int>>& pose_keys,
                   const std::vector<SE3d>& T_world_cam_before,
                   const std::vector<PointId>& point_ids,
                   const std::vector<Eigen::Vector3d>& p_world_before, std::int64_t start_frame) {
  const int n = s->num_cameras();
  Solution sol;
  sol.newest.assign(n, -1);
  sol.correction.resize(n);
  for (std::size_t k = 0; k < pose_keys.size(); ++k) {
    const auto [frame, c] = pose_keys[k];
    const SE3d T_world_cam = problem.T_cam_world[k].inverse();
    sol.T_world_cam[pose_keys[k]] = T_world_cam;
    if (FrameRecord* r = FindRecord(s, frame)) r->T_world_cam[c] = T_world_cam;
    if (frame > sol.newest[c]) {
      sol.newest[c] = frame;
      sol.correction[c] = T_world_cam * T_world_cam_before[k].inverse();
    }
  }
  for (FrameRecord& r : s->records) {
    if (r.frame <= start_frame) continue;
    for (int c = 0; c < n; ++c) {
      if (sol.newest[c] >= 0 && r.pose_valid[c]) {
        r.T_world_cam[c] = sol.correction[c] * r.T_world_cam[c];
      }
    }
  }
  for (int c = 0; c < n; ++c) {
    CameraSlot& cam = s->cameras[c];
    for (auto& [track_id, track] : cam.tracks) MoveHistory(sol, start_frame, &track.history);
    if (sol.newest[c] < 0) continue;
    cam.T_world_cam = sol.correction[c] * cam.T_world_cam;
    if (cam.has_previous) cam.T_world_cam_previous = sol.correction[c] * cam.T_world_cam_previous;
  }
  for (auto& [id, p] : s->points) MoveHistory(sol, start_frame, &p.history);
  for (std::size_t k = 0; k < point_ids.size(); ++k) {
    MapPoint* p = s->FindPoint(point_ids[k]);
    if (p == nullptr || p->machine.state() != MapPointState::kStatic) continue;
    p->estimate.p_world += problem.points_world[k] - p_world_before[k];
  }
  // A solve in the background arrives steps after its window was copied: the points mapped
  // since were triangulated from the poses before the correction and move with the camera that
  // saw them last, as its later poses do. Left where they were, they no longer fit the moved
  // cameras and fail the pose gate.
  for (auto& [id, p] : s->points) {
    if (p.birth_frame <= start_frame || p.history.empty()) continue;
    const int c = p.history.back().camera_index;
    if (c < 0 || c >= n || sol.newest[c] < 0) continue;
    const Eigen::Matrix3d R = sol.correction[c].rotation().matrix();
    p.estimate.p_world = sol.correction[c] * p.estimate.p_world;
    p.estimate.covariance = R * p.estimate.covariance * R.transpose();
    if (p.has_dynamic_position) {
      p.previous_dynamic_position = sol.correction[c] * p.previous_dynamic_position;
    }
  }
}

// Waits for the pending solve and applies it to the state as it is now.
void ApplyPending(SystemState* s) {
  PendingBundle job = std::move(*s->pending_bundle);
  s->pending_bundle.reset();
  auto [report, problem, outliers] = job.result.get();
  s->applied_bundle = report;
  if (!report.success) return;
  ApplySolution(s, problem, job.pose_keys, job.T_world_cam_before, job.point_ids,
                job.p_world_before, job.start_frame);
  RemoveObservations(s, problem, job.pose_keys, job.point_ids, outliers, job.start_frame);
}

}  // namespace

void AddFrameRecord(SystemState* s, FrameRecord record) {
  const CoSlamOptions& o = s->options;
  record.keyframe = o.ba_keyframes > 0 && IsKeyframe(*s, record);
  s->records.push_back(std::move(record));
  const int n = static_cast<int>(s->records.size());
  if (n <= o.ba_window) return;
  // Before the recent window: keyframes only, the newest ba_keyframes of them.
  std::deque<FrameRecord> kept;
  int older_keyframes = 0;
  for (int i = 0; i < n - o.ba_window; ++i) older_keyframes += s->records[i].keyframe ? 1 : 0;
  int skip = std::max(0, older_keyframes - o.ba_keyframes);
  for (int i = 0; i < n; ++i) {
    FrameRecord& r = s->records[i];
    if (i < n - o.ba_window) {
      if (!r.keyframe) continue;
      if (skip > 0) {
        --skip;
        continue;
      }
    }
    kept.push_back(std::move(r));
  }
  s->records = std::move(kept);
}

void RecordPastObservations(SystemState* s, PointId id,
                            const std::deque<TrackObservation>& history) {
  for (const TrackObservation& h : history) {
    const auto r =
        std::lower_bound(s->records.begin(), s->records.end(), h.frame,
                         [](const FrameRecord& x, std::int64_t frame) { return x.frame < frame; });
    if (r == s->records.end() || r->frame != h.frame) continue;
    const int c = h.camera_index;
    if (c < 0 || c >= static_cast<int>(r->pose_valid.size()) || !r->pose_valid[c]) continue;
    std::vector<std::pair<PointId, Eigen::Vector2d>>& obs = r->observations[c];
    if (std::any_of(obs.begin(), obs.end(), [id](const auto& o) { return o.first == id; })) {
      continue;
    }
    Eigen::Vector3d ray;
    if (!s->cameras[c].model->Unproject(h.uv, &ray) || !(ray.z() > 0.0)) continue;
    obs.emplace_back(id, ray.head<2>() / ray.z());
  }
}

void ApplyPendingBundleAdjustment(SystemState* s) {
  if (s->pending_bundle && s->frame >= s->pending_bundle->apply_frame) ApplyPending(s);
}

std::optional<BundleReport> RunBundleAdjustment(SystemState* s) {
  if (!s->options.ba_in_background) {
    BundleProblem problem;
    std::vector<std::pair<std::int64_t, int>> pose_keys;
    std::vector<PointId> point_ids;
    if (!BuildWindow(*s, &problem, &pose_keys, &point_ids)) return std::nullopt;
    std::vector<SE3d> T_world_cam_before;
    for (const SE3d& T_cam_world : problem.T_cam_world) {
      T_world_cam_before.push_back(T_cam_world.inverse());
    }
    const std::vector<Eigen::Vector3d> p_world_before = problem.points_world;
    std::vector<int> outliers;
    const BundleReport report =
        SolveWindow(&problem, SolverOptions(*s), s->options.ba_outlier_px, &outliers);
    if (!report.success) return report;
    ApplySolution(s, problem, pose_keys, T_world_cam_before, point_ids, p_world_before, s->frame);
    RemoveObservations(s, problem, pose_keys, point_ids, outliers, s->frame);
    return report;
  }
  // A solve not applied yet (its step has not come) is applied before the next window is
  // copied: one solve in flight at a time.
  if (s->pending_bundle) ApplyPending(s);
  std::optional<BundleReport> applied = std::move(s->applied_bundle);
  s->applied_bundle.reset();
  PendingBundle job;
  BundleProblem problem;
  if (!BuildWindow(*s, &problem, &job.pose_keys, &job.point_ids)) return applied;
  job.start_frame = s->frame;
  job.apply_frame = s->frame + s->options.ba_apply_after_frames;
  for (const SE3d& T_cam_world : problem.T_cam_world) {
    job.T_world_cam_before.push_back(T_cam_world.inverse());
  }
  job.p_world_before = problem.points_world;
  // The worker owns its copy of the window; nothing of the state is shared with it.
  job.result = std::async(std::launch::async, [problem = std::move(problem), bo = SolverOptions(*s),
                                               outlier_px = s->options.ba_outlier_px]() mutable {
    std::vector<int> outliers;
    BundleReport report = SolveWindow(&problem, bo, outlier_px, &outliers);
    return SolvedBundle{std::move(report), std::move(problem), std::move(outliers)};
  });
  s->pending_bundle = std::move(job);
  return applied;
}

void EstimateInterCameraPoses(SystemState* s) {
  const CoSlamOptions& o = s->options;
  if (o.inter_camera_min_static <= 0) return;
  for (const CameraGroup& g : s->groups.groups) {
    if (g.cameras.size() < 2) continue;
    bool needed = false;
    for (int c : g.cameras) {
      const CameraSlot& cam = s->cameras[c];
      if (cam.has_data && cam.pose_valid &&
          cam.health.num_static_inliers < o.inter_camera_min_static) {
        needed = true;
      }
    }
    if (!needed) continue;
    // Every posed camera of the group, its static inliers as fixed points, and the dynamic
    // points seen by two or more of them as free points.
    BundleProblem problem;
    std::map<int, int> pose_of_camera;
    for (int c : g.cameras) {
      const CameraSlot& cam = s->cameras[c];
      if (!cam.has_data || !cam.pose_valid) continue;
      pose_of_camera[c] = static_cast<int>(problem.T_cam_world.size());
      problem.T_cam_world.push_back(cam.T_world_cam.inverse());
      problem.pose_fixed.push_back(0);
    }
    if (pose_of_camera.size() < 2) continue;
    std::map<PointId, int> point_index;
    const auto add_point = [&](PointId id, const Eigen::Vector3d& p, bool fixed) {
      auto [it, inserted] = point_index.emplace(id, static_cast<int>(problem.points_world.size()));
      if (inserted) {
        problem.points_world.push_back(p);
        problem.point_fixed.push_back(fixed ? 1 : 0);
      }
      return it->second;
    };
    for (const auto& [c, pi] : pose_of_camera) {
      const CameraSlot& cam = s->cameras[c];
      for (const auto& [id, fi] : cam.static_inliers) {
        const MapPoint* p = s->FindPoint(id);
        Eigen::Vector2d xn;
        if (p == nullptr || !Unproject(cam, cam.features.uv_px[fi], &xn)) continue;
        problem.observations.push_back({pi, add_point(id, p->estimate.p_world, true), xn, 1.0});
      }
    }
    int num_dynamic = 0;
    for (const auto& [id, p] : s->points) {
      if (num_dynamic >= o.inter_camera_max_dynamic) break;
      if (!p.dynamic_now) continue;
      int seen = 0;
      for (int c : p.seen_cameras) seen += pose_of_camera.contains(c);
      if (seen < 2) continue;
      const int qi = add_point(id, p.estimate.p_world, false);
      for (std::size_t k = 0; k < p.seen_cameras.size(); ++k) {
        auto it = pose_of_camera.find(p.seen_cameras[k]);
        Eigen::Vector2d xn;
        if (it == pose_of_camera.end() || !Unproject(s->cameras[it->first], p.seen_uv[k], &xn)) {
          continue;
        }
        problem.observations.push_back({it->second, qi, xn, 6.0 / 1.0});  // CoSLAM sigma 6
      }
      ++num_dynamic;
    }
    if (num_dynamic == 0) continue;
    BundleOptions bo;
    bo.focal_px = MeanFocal(*s);
    bo.huber_px = o.ba_huber_px;
    bo.max_iterations = 40;
    const BundleReport report = AdjustBundle(&problem, bo);
    if (!report.success) continue;
    for (const auto& [c, pi] : pose_of_camera) {
      CameraSlot& cam = s->cameras[c];
      cam.T_world_cam = problem.T_cam_world[pi].inverse();
      cam.health.inter_camera_pose = true;
    }
    for (const auto& [id, qi] : point_index) {
      MapPoint* p = s->FindPoint(id);
      if (p != nullptr && !problem.point_fixed[qi]) p->estimate.p_world = problem.points_world[qi];
    }
  }
}

}  // namespace mavis::coslam::internal
