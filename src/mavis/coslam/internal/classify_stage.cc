// Map-point classification (CoSLAM's mapPointsClassify, thesis notes 3.2 step 5): for every
// point seen at this step, the evidence the state machine needs - the static re-triangulation
// over the current and the widest-baseline earlier views, the current-frame multi-view
// triangulation (the dynamic point's position now), their Mahalanobis tests, conditioning and
// motion - and the epipolar test over the point's recent frames.

#include <cmath>
#include <limits>
#include <vector>

#include "mavis/coslam/internal/system_state.h"
#include "mavis/geometry/triangulation.h"

namespace mavis::coslam::internal {
namespace {

struct Views {
  std::vector<PointView> views;
  std::vector<SE3d> T_cam_world;
  std::vector<Eigen::Vector2d> xn;

  bool Add(const CameraModel* camera, const SE3d& T_world_cam, const Eigen::Vector2d& uv) {
    Eigen::Vector3d ray;
    if (!camera->Unproject(uv, &ray)) return false;
    views.push_back({camera, T_world_cam, uv});
    T_cam_world.push_back(T_world_cam.inverse());
    xn.push_back(ray.head<2>() / ray.z());
    return true;
  }
  int size() const { return static_cast<int>(views.size()); }
};

struct Fit {
  bool in_front = false;
  PointEstimate estimate;
  bool consistent = false;
  bool well_conditioned = false;
};

Fit FitPoint(const CoSlamOptions& o, const Views& v, double focal_px, double pixel_variance,
             double max_sigma_ratio, double min_angle_deg = 0.0) {
  Fit f;
  if (v.size() < 2) return f;
  TriangulationOptions to;
  to.focal_px = focal_px;
  to.min_angle_deg = 0.0;
  to.max_error_px = std::numeric_limits<double>::max();
  const TriangulatedPoint t = TriangulatePoint(v.T_cam_world, v.xn, to);
  f.in_front = t.status == TriangulationStatus::kOk ||
               t.status == TriangulationStatus::kSmallAngle ||
               t.status == TriangulationStatus::kLargeError;
  if (!f.in_front || !t.point_world.allFinite() || !t.covariance.allFinite() ||
      t.covariance.isZero() || !PlausiblePoint(o, t.point_world, v.T_cam_world, min_angle_deg)) {
    f.in_front = false;
    return f;
  }
  f.estimate.p_world = t.point_world;
  f.estimate.covariance = t.covariance;
  f.consistent = IsStaticConsistent(f.estimate, v.views, pixel_variance, 1.0);
  double min_distance = std::numeric_limits<double>::infinity();
  for (const PointView& pv : v.views) {
    min_distance = std::min(min_distance, (pv.T_world_cam.translation() - t.point_world).norm());
  }
  f.well_conditioned = std::sqrt(t.covariance.trace()) <= max_sigma_ratio * min_distance;
  return f;
}

}  // namespace

void ClassifyPoints(SystemState* s, MapCounts* counts) {
  const CoSlamOptions& o = s->options;
  double focal_sum = 0.0;
  for (const CameraSlot& c : s->cameras) focal_sum += c.focal_px;
  const double focal_px = focal_sum / s->num_cameras();
  std::vector<PointId> to_erase;

  for (auto& [id, p] : s->points) {
    p.dynamic_now = false;
    const bool outlier = p.pose_outlier;
    p.pose_outlier = false;
    if (p.num_cameras_now == 0) {
      // Not seen: nothing to classify. Moving points that left every view are forgotten.
      if (p.machine.state() != MapPointState::kStatic &&
          s->frame - p.last_seen_frame > o.history_frames) {
        to_erase.push_back(id);
      }
      // Static points out of every view this long leave the map (CoSLAM keeps them in an
      // inactive list; nothing here re-finds them, and registration matches all static points).
      if (p.machine.state() == MapPointState::kStatic && o.active_frames > 0 &&
          s->frame - p.last_seen_frame > o.active_frames) {
        to_erase.push_back(id);
      }
      continue;
    }
    if (p.machine.state() == MapPointState::kStatic) {
      bool plausible = true;
      for (int c : p.seen_cameras) {
        const double d = (p.estimate.p_world - s->cameras[c].T_world_cam.translation()).norm();
        plausible &= d >= o.min_point_distance_m && d <= o.max_point_distance_m;
      }
      if (!plausible) {
        to_erase.push_back(id);
        continue;
      }
      MapPointEvidence e;
      e.num_cameras = p.num_cameras_now;
      e.pose_inlier = !outlier;
      p.machine.Update(e);
      continue;
    }

    Views now;
    for (std::size_t k = 0; k < p.seen_cameras.size(); ++k) {
      const CameraSlot& cam = s->cameras[p.seen_cameras[k]];
      now.Add(cam.model.get(), cam.T_world_cam, p.seen_uv[k]);
    }
    // Static re-triangulation: the current views plus, per camera, its earlier view farthest
    // from where the camera is now.
    Views with_past = now;
    for (int c : p.seen_cameras) {
      const CameraSlot& cam = s->cameras[c];
      const TrackObservation* widest = nullptr;
      double widest_m = 0.0;
      for (const TrackObservation& h : p.history) {
        if (h.camera_index != c || h.frame >= s->frame) continue;
        const double d = (h.T_world_cam.translation() - cam.T_world_cam.translation()).norm();
        if (d > widest_m) {
          widest_m = d;
          widest = &h;
        }
      }
      if (widest != nullptr) with_past.Add(cam.model.get(), widest->T_world_cam, widest->uv);
    }

    MapPointEvidence e;
    e.num_cameras = p.num_cameras_now;
    e.num_views = now.size();
    e.pose_inlier = !outlier;
    const Fit dyn = FitPoint(o, now, focal_px, o.classify_pixel_variance, o.max_sigma_depth_ratio);
    e.dynamic_consistent = dyn.consistent;
    e.well_conditioned = dyn.in_front && dyn.well_conditioned;
    if (now.size() > 2 && dyn.in_front) {
      // The same without the view of the largest Mahalanobis distance.
      int worst = -1;
      double worst_d = -1.0;
      for (int k = 0; k < now.size(); ++k) {
        const std::optional<double> d =
            MahalanobisReprojection(dyn.estimate, now.views[k], o.classify_pixel_variance);
        const double dk = d ? *d : std::numeric_limits<double>::infinity();
        if (dk > worst_d) {
          worst_d = dk;
          worst = k;
        }
      }
      Views reduced;
      for (int k = 0; k < now.size(); ++k) {
        if (k != worst) {
          reduced.Add(now.views[k].camera, now.views[k].T_world_cam, now.views[k].uv);
        }
      }
      const Fit r =
          FitPoint(o, reduced, focal_px, o.classify_pixel_variance, o.max_sigma_depth_ratio);
      e.consistent_without_worst = r.consistent;
    }
    const Fit st = FitPoint(o, with_past, focal_px, o.classify_pixel_variance,
                            o.max_sigma_depth_ratio, o.triangulation_min_angle_deg);
    e.static_consistent = with_past.size() > now.size() && st.in_front && st.consistent;
    if (dyn.in_front && p.has_dynamic_position) {
      e.moved_little = (dyn.estimate.p_world - p.previous_dynamic_position).norm() <=
                       2.0 * std::sqrt(dyn.estimate.covariance.trace());
    }

    const std::vector<TrackObservation> track(p.history.begin(), p.history.end());
    const DynamicCheckResult verdict =
        CheckDynamicTrack(track, s->camera_ptrs, o.dynamic_check, s->after_merge());
    // Each camera's own track on its own: its oldest, middle and current views fitted as one
    // static point. A wrong inter-camera match (two static points, one per camera) triangulates
    // consistently at every instant and fails the tests across cameras like a moving point, but
    // each camera's own track fits a static point; a moving point's does not. (The epipolar
    // test per track cannot make that call when cameras and target move in one horizontal
    // plane: any two rays then meet.) Only a point that some camera sees move, with enough
    // parallax to tell, and no camera sees static may become or stay dynamic: a match of a
    // moving feature in one camera with a static one in the other is a ghost too.
    bool some_camera_sees_motion = false;
    bool some_camera_sees_static = false;
    for (int c : p.seen_cameras) {
      std::vector<const TrackObservation*> own;
      for (const TrackObservation& h : p.history) {
        if (h.camera_index == c) own.push_back(&h);
      }
      if (own.size() < 3) continue;
      const CameraSlot& cam = s->cameras[c];
      Views v;
      for (std::size_t k : {std::size_t{0}, own.size() / 2, own.size() - 1}) {
        v.Add(cam.model.get(), own[k]->T_world_cam, own[k]->uv);
      }
      const Fit f = FitPoint(o, v, focal_px, o.classify_pixel_variance, o.max_sigma_depth_ratio);
      // Without parallax every track fits: no evidence.
      const double baseline_m =
          (own.front()->T_world_cam.translation() - own.back()->T_world_cam.translation()).norm();
      const double depth_m =
          f.in_front ? (f.estimate.p_world - cam.T_world_cam.translation()).norm() : 0.0;
      const bool judged = f.in_front && f.well_conditioned && baseline_m > 0.05 * depth_m;
      some_camera_sees_motion |= judged && !f.consistent;
      some_camera_sees_static |= judged && f.consistent;
      if (!judged && dyn.in_front && dyn.well_conditioned && own.size() >= 5) {
        // A camera that (almost) stands still has no parallax of its own, but the position
        // triangulated now across cameras must project where its oldest view saw the point if
        // the point is static; a moving point has left that pixel. A wrong match between cameras
        // projects back onto its old pixels too (the camera did not move), so it stays static.
        const std::optional<double> d = MahalanobisReprojection(
            dyn.estimate, {cam.model.get(), own.front()->T_world_cam, own.front()->uv},
            o.classify_pixel_variance);
        if (d) {
          some_camera_sees_motion |= *d > 3.0;
          some_camera_sees_static |= *d <= 1.0;
        }
      }
    }
    if (!some_camera_sees_motion || some_camera_sees_static) {
      e.dynamic_consistent = false;
      e.consistent_without_worst = false;
    }

    const bool is_new = p.machine.age_frames() + 1 <= o.state.new_point_frames;
    if (p.machine.state() == MapPointState::kUncertain && !is_new && e.static_consistent &&
        verdict.verdict == DynamicCheckVerdict::kStatic) {
      // A pose outlier whose track keeps the epipolar constraint and whose views still fit one
      // static point: restored to static. CoSLAM's machine would call it dynamic (it is
      // consistent now) until it had moved little for 50 frames.
      p.machine = MapPointStateMachine(MapPointState::kStatic, o.state);
      p.estimate = st.estimate;
      RecordPastObservations(s, id, p.history);
      continue;
    }
    // A track that breaks the epipolar constraint is not static whatever one triangulation says.
    if (verdict.verdict == DynamicCheckVerdict::kDynamic) e.static_consistent = false;
    p.machine.Update(e);
    switch (p.machine.state()) {
      case MapPointState::kStatic:
        if (st.in_front) p.estimate = st.estimate;
        p.has_dynamic_position = false;
        RecordPastObservations(s, id, p.history);
        break;
      case MapPointState::kDynamic:
        if (dyn.in_front) {
          p.estimate = dyn.estimate;
          p.previous_dynamic_position = dyn.estimate.p_world;
          p.has_dynamic_position = true;
          p.dynamic_now = p.num_cameras_now >= 2;
        }
        break;
      case MapPointState::kUncertain:
        break;
      case MapPointState::kFalse:
        to_erase.push_back(id);
        break;
    }
  }
  for (PointId id : to_erase) s->points.erase(id);
  if (!to_erase.empty()) s->DropDanglingAssociations();
  counts->num_false_removed += static_cast<int>(to_erase.size());
}

}  // namespace mavis::coslam::internal
