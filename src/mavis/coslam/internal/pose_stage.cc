// Per-camera pose estimation against the shared map (CoSLAM's poseUpdate) and the registration
// of cameras that are new or lost; then the step's posed observations go into the histories.

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "mavis/coslam/camera_pose_estimator.h"
#include "mavis/coslam/internal/system_state.h"
#include "mavis/features/matcher.h"
#include "mavis/geometry/pnp.h"

namespace mavis::coslam::internal {
namespace {

CameraPoseOptions PoseOptions(const SystemState& s, int camera) {
  CameraPoseOptions o;
  o.pixel_variance = s.options.pose_pixel_variance;
  o.gate = s.options.pose_gate * (s.after_merge() ? s.options.after_merge_gate_factor : 1.0);
  o.pnp_max_error_px = s.options.pnp_max_error_px;
  o.min_inliers = s.options.min_pose_inliers;
  o.seed = s.options.seed + static_cast<std::uint64_t>(s.frame) * 16 + camera;
  return o;
}

// The static map points camera c sees now through its associations.
void StaticCorrespondences(SystemState* s, int c, std::vector<PoseCorrespondence>* corr,
                           std::vector<std::pair<PointId, int>>* which) {
  CameraSlot& cam = s->cameras[c];
  for (int i = 0; i < cam.features.size(); ++i) {
    const TrackRecord& r = cam.tracks.at(cam.features.track_ids[i]);
    if (r.point == kInvalidPointId) continue;
    const MapPoint* p = s->FindPoint(r.point);
    if (p == nullptr || p->machine.state() != MapPointState::kStatic) continue;
    corr->push_back({p->estimate, cam.features.uv_px[i]});
    which->push_back({r.point, i});
  }
}

void AcceptPose(SystemState* s, int c, const CameraPoseResult& r,
                const std::vector<PoseCorrespondence>& corr,
                const std::vector<std::pair<PointId, int>>& which) {
  CameraSlot& cam = s->cameras[c];
  cam.T_world_cam = r.T_world_cam;
  cam.covariance = r.covariance;
  cam.pose_valid = true;
  cam.state = CameraState::kTracking;
  cam.reason.clear();
  cam.failed_frames = 0;
  cam.health.num_static_inliers = r.num_inliers;
  cam.health.num_static_outliers = static_cast<int>(corr.size()) - r.num_inliers;
  cam.health.reprojection_rms_px = r.rms_px;
  const double gate = PoseOptions(*s, c).gate;
  for (std::size_t k = 0; k < which.size(); ++k) {
    MapPoint* p = s->FindPoint(which[k].first);
    if (r.inlier_mask[k]) {
      cam.static_inliers.push_back(which[k]);
      if (s->options.refine_points) {
        const PointView view{cam.model.get(), cam.T_world_cam, corr[k].uv_px};
        RefinePointSequential(view, s->options.pose_pixel_variance, gate, &p->estimate);
      }
    } else {
      p->pose_outlier = true;
    }
  }
}

// ORB matching of the camera's features against the static points with descriptors, then
// PnP-RANSAC; the inliers become associations.
bool Register(SystemState* s, int c) {
  CameraSlot& cam = s->cameras[c];
  const CameraFeatures& f = cam.features;
  if (f.descriptors.empty()) {
    cam.reason = "no descriptors to register against the map";
    return false;
  }
  std::vector<PointId> ids;
  cv::Mat train;
  for (const auto& [id, p] : s->points) {
    if (p.machine.state() != MapPointState::kStatic || p.descriptor.empty()) continue;
    ids.push_back(id);
    train.push_back(p.descriptor);
  }
  if (static_cast<int>(ids.size()) < s->options.register_min_inliers) {
    cam.reason = fmt::format("{} static points with descriptors in the map", ids.size());
    return false;
  }
  std::vector<std::uint8_t> valid(f.size());
  for (int i = 0; i < f.size(); ++i) valid[i] = f.has_descriptor(i) && cam.xn_ok[i];
  features::MatchOptions mo;
  mo.max_ratio = s->options.descriptor_ratio;
  mo.mutual = true;
  mo.max_distance = s->options.max_descriptor_distance;
  const std::vector<features::Match> matches =
      features::MatchBinary(f.descriptors, train, mo, valid);
  if (static_cast<int>(matches.size()) < s->options.register_min_inliers) {
    cam.reason = fmt::format("registration: {} matches to the map, need {}", matches.size(),
                             s->options.register_min_inliers);
    return false;
  }
  std::vector<Eigen::Vector2d> xn;
  std::vector<Eigen::Vector3d> pts;
  for (const features::Match& m : matches) {
    xn.push_back(cam.xn[m.query]);
    pts.push_back(s->points.at(ids[m.train]).estimate.p_world);
  }
  PnpOptions po;
  po.focal_px = cam.focal_px;
  po.max_error_px = s->options.pnp_max_error_px;
  po.min_inliers = s->options.register_min_inliers;
  po.ransac.seed = s->options.seed + static_cast<std::uint64_t>(s->frame) * 16 + c;
  const PnpResult r = EstimatePnp(xn, pts, po);
  if (!r.success) {
    cam.reason = "registration: " + r.message;
    return false;
  }
  for (std::size_t k = 0; k < matches.size(); ++k) {
    if (!r.inlier_mask[k]) continue;
    cam.tracks[f.track_ids[matches[k].query]].point = ids[matches[k].train];
  }
  return true;
}

SE3d PredictPose(const CameraSlot& cam) {
  // Constant velocity in the camera frame: the last step's motion once more.
  if (!cam.has_previous) return cam.T_world_cam;
  const SE3d delta = cam.T_world_cam_previous.inverse() * cam.T_world_cam;
  return cam.T_world_cam * delta;
}

}  // namespace

void EstimatePoses(SystemState* s) {
  for (int c = 0; c < s->num_cameras(); ++c) {
    CameraSlot& cam = s->cameras[c];
    cam.static_inliers.clear();
    if (!cam.has_data) continue;
    const bool was_tracking = cam.state == CameraState::kTracking;
    const bool had_pose = cam.pose_valid;
    if (!was_tracking && !Register(s, c)) {
      cam.pose_valid = false;
      continue;  // reason set by Register; the state stays
    }
    std::vector<PoseCorrespondence> corr;
    std::vector<std::pair<PointId, int>> which;
    StaticCorrespondences(s, c, &corr, &which);
    const SE3d predicted = was_tracking ? PredictPose(cam) : cam.T_world_cam;
    CameraPoseOptions po = PoseOptions(*s, c);
    CameraPoseResult r = EstimateCameraPose(*cam.model, predicted, corr, po);
    if (r.success) {
      if (had_pose && was_tracking) {
        cam.T_world_cam_previous = cam.T_world_cam;
        cam.has_previous = true;
      } else {
        cam.has_previous = false;  // no motion to extrapolate across a gap
      }
      AcceptPose(s, c, r, corr, which);
      continue;
    }
    cam.pose_valid = false;
    cam.health.num_static_inliers = 0;
    cam.health.num_static_outliers = static_cast<int>(corr.size());
    cam.reason = r.message;
    if (was_tracking && ++cam.failed_frames >= s->options.lost_after_frames) {
      cam.state = CameraState::kLost;
      cam.has_previous = false;
    }
  }
}

void RecordObservations(SystemState* s) {
  const int keep = s->options.history_frames;
  for (auto& [id, p] : s->points) {
    p.seen_cameras.clear();
    p.seen_uv.clear();
    p.num_cameras_now = 0;
  }
  for (int c = 0; c < s->num_cameras(); ++c) {
    CameraSlot& cam = s->cameras[c];
    cam.health.num_mapped = 0;
    cam.health.num_dynamic = 0;
    if (!cam.has_data || !cam.pose_valid) continue;
    for (int i = 0; i < cam.features.size(); ++i) {
      if (!cam.xn_ok[i]) continue;
      TrackRecord& r = cam.tracks.at(cam.features.track_ids[i]);
      const TrackObservation obs{c, s->frame, cam.features.uv_px[i], cam.T_world_cam};
      AppendHistory(&r.history, obs, keep);
      if (r.point == kInvalidPointId) continue;
      MapPoint* p = s->FindPoint(r.point);
      if (p == nullptr) {
        r.point = kInvalidPointId;
        continue;
      }
      // One observation per camera and step: a second track on the same point is a duplicate.
      if (std::find(p->seen_cameras.begin(), p->seen_cameras.end(), c) != p->seen_cameras.end()) {
        r.point = kInvalidPointId;
        continue;
      }
      ++cam.health.num_mapped;
      p->seen_cameras.push_back(c);
      p->seen_uv.push_back(cam.features.uv_px[i]);
      p->last_seen_frame = s->frame;
      AppendHistory(&p->history, obs, keep);
    }
  }
  for (auto& [id, p] : s->points) p.num_cameras_now = static_cast<int>(p.seen_cameras.size());
}

}  // namespace mavis::coslam::internal
