// Bundle adjustment over the recent steps of all cameras (CoSLAM's requestForBA, every
// ba_interval steps, in the step or on a worker thread) and the inter-camera pose estimation over
// shared dynamic points (CoSLAM's InterCamPoseEstimator, which its main loop leaves commented out).

#include <algorithm>
#include <future>
#include <map>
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

// The window: every posed camera of the last ba_window records and the static points seen
// twice or more in it. *pose_keys gets (record frame, camera) per pose, *point_ids the points.
bool BuildWindow(const SystemState& s, BundleProblem* problem,
                 std::vector<std::pair<std::int64_t, int>>* pose_keys,
                 std::vector<PointId>* point_ids) {
  const CoSlamOptions& o = s.options;
  if (static_cast<int>(s.records.size()) < 2) return false;
  const int first = std::max(0, static_cast<int>(s.records.size()) - o.ba_window);
  // The oldest step of the window holds the gauge; one posed camera there does not fix the
  // scale, so then the next step is held too.
  int num_fixed_records = 1;
  {
    const FrameRecord& r0 = s.records[first];
    if (std::count(r0.pose_valid.begin(), r0.pose_valid.end(), 1) < 2) num_fixed_records = 2;
  }
  std::map<PointId, int> point_index;
  std::map<PointId, int> observation_count;
  for (int ri = first; ri < static_cast<int>(s.records.size()); ++ri) {
    for (int c = 0; c < s.num_cameras(); ++c) {
      for (const auto& [id, xn] : s.records[ri].observations[c]) ++observation_count[id];
    }
  }
  for (int ri = first; ri < static_cast<int>(s.records.size()); ++ri) {
    const FrameRecord& r = s.records[ri];
    for (int c = 0; c < s.num_cameras(); ++c) {
      if (!r.pose_valid[c]) continue;
      const int pi = static_cast<int>(problem->T_cam_world.size());
      pose_keys->emplace_back(r.frame, c);
      problem->T_cam_world.push_back(r.T_world_cam[c].inverse());
      problem->pose_fixed.push_back(ri - first < num_fixed_records ? 1 : 0);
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

FrameRecord* FindRecord(SystemState* s, std::int64_t frame) {
  for (FrameRecord& r : s->records) {
    if (r.frame == frame) return &r;
  }
  return nullptr;
}

// Waits for the pending solve and applies it to the state as it is now. The window's records
// take the solved poses. Every camera's later poses (the records after the copy, its current
// and previous pose) were tracked against the uncorrected map: they move with the correction of
// the camera's newest pose in the window (T_new = D T_old, D = T_solved T_copied^-1), as a
// synchronous solve would have moved them before they were tracked. A point moves by its
// solved change (p_solved - p_copied), so that what the pose stage's refinement added since
// the copy stays; points erased or no longer static since are left alone.
void ApplyPending(SystemState* s) {
  PendingBundle job = std::move(*s->pending_bundle);
  s->pending_bundle.reset();
  auto [report, problem] = job.result.get();
  s->applied_bundle = report;
  if (!report.success) return;
  const int n = s->num_cameras();
  std::vector<std::int64_t> newest(n, -1);
  std::vector<SE3d> correction(n);
  for (std::size_t k = 0; k < job.pose_keys.size(); ++k) {
    const auto [frame, c] = job.pose_keys[k];
    const SE3d T_world_cam = problem.T_cam_world[k].inverse();
    if (FrameRecord* r = FindRecord(s, frame)) r->T_world_cam[c] = T_world_cam;
    if (frame > newest[c]) {
      newest[c] = frame;
      correction[c] = T_world_cam * job.T_world_cam_before[k].inverse();
    }
  }
  for (FrameRecord& r : s->records) {
    if (r.frame <= job.start_frame) continue;
    for (int c = 0; c < n; ++c) {
      if (newest[c] >= 0 && r.pose_valid[c]) r.T_world_cam[c] = correction[c] * r.T_world_cam[c];
    }
  }
  for (int c = 0; c < n; ++c) {
    if (newest[c] < 0) continue;
    CameraSlot& cam = s->cameras[c];
    cam.T_world_cam = correction[c] * cam.T_world_cam;
    if (cam.has_previous) cam.T_world_cam_previous = correction[c] * cam.T_world_cam_previous;
  }
  for (std::size_t k = 0; k < job.point_ids.size(); ++k) {
    MapPoint* p = s->FindPoint(job.point_ids[k]);
    if (p == nullptr || p->machine.state() != MapPointState::kStatic) continue;
    p->estimate.p_world += problem.points_world[k] - job.p_world_before[k];
  }
}

}  // namespace

void ApplyPendingBundleAdjustment(SystemState* s) {
  if (s->pending_bundle && s->frame >= s->pending_bundle->apply_frame) ApplyPending(s);
}

std::optional<BundleReport> RunBundleAdjustment(SystemState* s) {
  if (!s->options.ba_in_background) {
    BundleProblem problem;
    std::vector<std::pair<std::int64_t, int>> pose_keys;
    std::vector<PointId> point_ids;
    if (!BuildWindow(*s, &problem, &pose_keys, &point_ids)) return std::nullopt;
    const BundleReport report = AdjustBundle(&problem, SolverOptions(*s));
    if (!report.success) return report;
    for (std::size_t k = 0; k < pose_keys.size(); ++k) {
      const auto [frame, c] = pose_keys[k];
      const SE3d T_world_cam = problem.T_cam_world[k].inverse();
      FindRecord(s, frame)->T_world_cam[c] = T_world_cam;
      if (frame == s->records.back().frame) {
        CameraSlot& cam = s->cameras[c];
        if (cam.pose_valid) cam.T_world_cam = T_world_cam;
      }
    }
    for (std::size_t k = 0; k < point_ids.size(); ++k) {
      MapPoint* p = s->FindPoint(point_ids[k]);
      if (p != nullptr) p->estimate.p_world = problem.points_world[k];
    }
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
  job.result = std::async(std::launch::async,
                          [problem = std::move(problem), bo = SolverOptions(*s)]() mutable {
                            BundleReport report = AdjustBundle(&problem, bo);
                            return std::make_pair(std::move(report), std::move(problem));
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
