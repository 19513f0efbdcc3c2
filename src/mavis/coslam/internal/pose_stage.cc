// Per-camera pose estimation against the shared map (CoSLAM's poseUpdate) and the registration
// of cameras that are new or lost; then the step's posed observations go into the histories.

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include "mavis/coslam/camera_pose_estimator.h"
#include "mavis/coslam/internal/system_state.h"
#include "mavis/features/matcher.h"
#include "mavis/geometry/essential.h"
#include "mavis/geometry/pnp.h"
#include "mavis/geometry/triangulation.h"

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
    // A point at the camera pins its translation: never a pose constraint.
    if ((p->estimate.p_world - cam.T_world_cam.translation()).norm() <
        s->options.min_point_distance_m) {
      continue;
    }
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

// A lost camera c that the map cannot place (too few mapped points in its view: a lost camera
// maps nothing, so it would stay lost) is placed from a tracking camera a it overlaps with, as
// the map was started: the essential matrix of their descriptor matches gives the relative pose
// up to scale, and the inliers whose feature in a has a static point give the scale (their
// distances from a in the map against the unit-baseline triangulation). The inliers become c's
// associations: to the point a sees, or to a new static point triangulated from the two views.
// The pose solve that follows checks the placement; `created` gets the new points' ids.
bool PlaceFromCamera(SystemState* s, int c, int a, std::vector<PointId>* created) {
  const CoSlamOptions& o = s->options;
  CameraSlot& cam = s->cameras[c];
  CameraSlot& ref = s->cameras[a];
  const CameraFeatures& fc = cam.features;
  const CameraFeatures& fa = ref.features;
  std::vector<std::pair<int, int>> pairs = MatchCamerasByDescriptor(*s, a, c);
  if (static_cast<int>(pairs.size()) < o.init_min_matches) return false;
  EssentialOptions eo;
  eo.max_error_px = o.init_max_epipolar_px;
  eo.focal_px = 0.5 * (ref.focal_px + cam.focal_px);
  eo.ransac.seed = o.seed + static_cast<std::uint64_t>(s->frame) * 16 + c;
  std::vector<Eigen::Vector2d> xa, xc;
  EssentialResult E;
  RelativePose rel;
  const auto solve = [&] {
    xa.clear();
    xc.clear();
    for (const auto& [i, j] : pairs) {
      xa.push_back(ref.xn[i]);
      xc.push_back(cam.xn[j]);
    }
    E = EstimateEssential(xa, xc, eo);
    if (!E.success) return false;
    rel = RecoverRelativePose(E.model, xa, xc, E.inlier_mask);
    return rel.success;
  };
  // As the initialiser: the unconstrained matches are seeds, then every feature is searched
  // along the epipolar lines of their relative pose.
  if (!solve() || E.num_inliers < o.init_min_matches / 2) return false;
  std::vector<std::pair<int, int>> more =
      MatchCamerasAlongEpipolarLines(*s, a, c, SE3d(), rel.T_2_1.inverse());
  if (more.size() > pairs.size()) pairs = std::move(more);
  if (!solve() || E.num_inliers < o.init_min_points) return false;
  // In a's camera frame with a unit baseline.
  const std::vector<SE3d> T_cam_a = {SE3d(), rel.T_2_1};
  TriangulationOptions to;
  to.focal_px = eo.focal_px;
  to.min_angle_deg = o.init_min_angle_deg;
  to.max_error_px = o.triangulation_max_error_px;
  const SE3d T_a_world = ref.T_world_cam.inverse();
  std::vector<TriangulatedPoint> tri(pairs.size());
  std::vector<double> ratios;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!rel.in_front_mask[k]) continue;
    tri[k] = TriangulatePoint(T_cam_a, std::vector<Eigen::Vector2d>{xa[k], xc[k]}, to);
    if (!tri[k].ok()) continue;
    const TrackRecord& ra = ref.tracks.at(fa.track_ids[pairs[k].first]);
    const MapPoint* p = ra.point == kInvalidPointId ? nullptr : s->FindPoint(ra.point);
    if (p == nullptr || p->machine.state() != MapPointState::kStatic) continue;
    ratios.push_back((T_a_world * p->estimate.p_world).norm() / tri[k].point_world.norm());
  }
  if (static_cast<int>(ratios.size()) < o.place_min_scale_points) return false;
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  const double scale = ratios[ratios.size() / 2];
  const int agreeing = static_cast<int>(std::count_if(
      ratios.begin(), ratios.end(), [scale](double r) { return std::abs(r / scale - 1.0) < 0.1; }));
  if (!(scale > 0.0) || 2 * agreeing < static_cast<int>(ratios.size())) return false;

  const SE3d T_a_c = rel.T_2_1.inverse();
  cam.T_world_cam = ref.T_world_cam * SE3d(T_a_c.rotation(), scale * T_a_c.translation());
  const std::vector<SE3d> T_cam_world = {T_a_world, cam.T_world_cam.inverse()};
  const Eigen::Matrix3d R = ref.T_world_cam.rotation().matrix();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!tri[k].ok()) continue;
    TrackRecord& rc = cam.tracks.at(fc.track_ids[pairs[k].second]);
    TrackRecord& ra = ref.tracks.at(fa.track_ids[pairs[k].first]);
    if (ra.point != kInvalidPointId) {
      const MapPoint* p = s->FindPoint(ra.point);
      if (p != nullptr && p->machine.state() == MapPointState::kStatic) rc.point = ra.point;
      continue;
    }
    PointEstimate e;
    e.p_world = ref.T_world_cam * (scale * tri[k].point_world);
    e.covariance = scale * scale * R * tri[k].covariance * R.transpose();
    if (!PlausiblePoint(o, e.p_world, T_cam_world, o.init_min_angle_deg)) continue;
    const PointId id = s->AddPoint(e, MapPointState::kStatic);
    s->points.at(id).descriptor = fa.descriptors.row(pairs[k].first).clone();
    ra.point = id;
    rc.point = id;
    created->push_back(id);
  }
  return true;
}

// Static points camera c does not track now, projected with T_world_cam and matched by
// descriptor to its untracked features near the projection (best within the radius, ratio to
// the second best, one feature per point); the matches become track associations. Returns how
// many.
int RefindPoints(SystemState* s, int c, const SE3d& T_world_cam) {
  const CoSlamOptions& o = s->options;
  CameraSlot& cam = s->cameras[c];
  const CameraFeatures& f = cam.features;
  if (o.refind_radius_px <= 0.0 || f.descriptors.empty()) return 0;
  const CameraModel& model = *cam.model;
  // Untracked features with descriptors, on a coarse grid for the radius search.
  const double cell = std::max(1.0, o.refind_radius_px);
  const int gw = static_cast<int>(std::ceil(model.width() / cell)) + 1;
  const int gh = static_cast<int>(std::ceil(model.height() / cell)) + 1;
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(gw) * gh);
  std::unordered_set<PointId> tracked;
  for (int i = 0; i < f.size(); ++i) {
    const TrackRecord& r = cam.tracks.at(f.track_ids[i]);
    if (r.point != kInvalidPointId) {
      tracked.insert(r.point);
      continue;
    }
    if (!f.has_descriptor(i) || !cam.xn_ok[i]) continue;
    const int gx = std::clamp(static_cast<int>(f.uv_px[i].x() / cell), 0, gw - 1);
    const int gy = std::clamp(static_cast<int>(f.uv_px[i].y() / cell), 0, gh - 1);
    grid[static_cast<std::size_t>(gy) * gw + gx].push_back(i);
  }
  const SE3d T_cam_world = T_world_cam.inverse();
  // feature -> (distance, point): the best point per feature.
  std::unordered_map<int, std::pair<int, PointId>> claim;
  const double r2 = o.refind_radius_px * o.refind_radius_px;
  for (const auto& [id, p] : s->points) {
    if (p.machine.state() != MapPointState::kStatic || p.descriptor.empty()) continue;
    if (tracked.contains(id)) continue;
    const Eigen::Vector3d p_cam = T_cam_world * p.estimate.p_world;
    if (p_cam.z() < 0.1) continue;
    Eigen::Vector2d uv;
    if (!model.Project(p_cam, &uv, nullptr)) continue;
    if (uv.x() < 0 || uv.y() < 0 || uv.x() >= model.width() || uv.y() >= model.height()) continue;
    const int gx = static_cast<int>(uv.x() / cell), gy = static_cast<int>(uv.y() / cell);
    int best = -1, best_d = 1 << 30, second_d = 1 << 30;
    for (int y = std::max(0, gy - 1); y <= std::min(gh - 1, gy + 1); ++y) {
      for (int x = std::max(0, gx - 1); x <= std::min(gw - 1, gx + 1); ++x) {
        for (int i : grid[static_cast<std::size_t>(y) * gw + x]) {
          if ((f.uv_px[i] - uv).squaredNorm() > r2) continue;
          const int d =
              static_cast<int>(cv::norm(p.descriptor, f.descriptors.row(i), cv::NORM_HAMMING));
          if (d < best_d) {
            second_d = best_d;
            best_d = d;
            best = i;
          } else if (d < second_d) {
            second_d = d;
          }
        }
      }
    }
    if (best < 0 || best_d > o.refind_max_distance) continue;
    if (second_d < (1 << 30) && best_d > o.refind_ratio * second_d) continue;
    auto it = claim.find(best);
    if (it == claim.end() || best_d < it->second.first) claim[best] = {best_d, id};
  }
  for (const auto& [i, dp] : claim) cam.tracks.at(f.track_ids[i]).point = dp.second;
  return static_cast<int>(claim.size());
}

SE3d PredictPose(const CameraSlot& cam) {
  // Constant velocity in the camera frame: the last step's motion once more.
  if (!cam.has_previous) return cam.T_world_cam;
  const SE3d delta = cam.T_world_cam_previous.inverse() * cam.T_world_cam;
  return cam.T_world_cam * delta;
}

}  // namespace

// The pose of camera c from its associations (tracked, registered or placed), predicted from its
// motion while it tracks.
void SolvePose(SystemState* s, int c, bool was_tracking, bool had_pose) {
  CameraSlot& cam = s->cameras[c];
  std::vector<PoseCorrespondence> corr;
  std::vector<std::pair<PointId, int>> which;
  StaticCorrespondences(s, c, &corr, &which);
  const SE3d predicted = was_tracking ? PredictPose(cam) : cam.T_world_cam;
  CameraPoseOptions po = PoseOptions(*s, c);
  CameraPoseResult r = EstimateCameraPose(*cam.model, predicted, corr, po);
  if (r.success && RefindPoints(s, c, r.T_world_cam) > 0) {
    // Once more with the re-found points; the first solve stands if this one fails.
    std::vector<PoseCorrespondence> corr2;
    std::vector<std::pair<PointId, int>> which2;
    StaticCorrespondences(s, c, &corr2, &which2);
    CameraPoseResult r2 = EstimateCameraPose(*cam.model, r.T_world_cam, corr2, po);
    std::unordered_set<PointId> before;
    for (const auto& [id, i] : which) before.insert(id);
    // A re-found association that is no inlier is a wrong match, not evidence against its
    // point: cut it rather than let the point count as a pose outlier.
    std::vector<PoseCorrespondence> corr3;
    std::vector<std::pair<PointId, int>> which3;
    std::vector<char> mask3;
    for (std::size_t k = 0; k < which2.size(); ++k) {
      const bool refound = !before.contains(which2[k].first);
      if (refound && !(r2.success && r2.inlier_mask[k])) {
        cam.tracks.at(cam.features.track_ids[which2[k].second]).point = kInvalidPointId;
        continue;
      }
      corr3.push_back(corr2[k]);
      which3.push_back(which2[k]);
      if (r2.success) mask3.push_back(r2.inlier_mask[k]);
    }
    if (r2.success) {
      r = std::move(r2);
      r.inlier_mask = std::move(mask3);
      corr = std::move(corr3);
      which = std::move(which3);
      cam.health.num_refound = static_cast<int>(which.size()) - static_cast<int>(before.size());
    }
  }
  if (r.success && s->frame == s->initial_frame && had_pose && was_tracking) {
    // Initialised this step: the initialiser's pose stands, its points were triangulated
    // from it (the solve only gates).
    r.T_world_cam = cam.T_world_cam;
  }
  if (r.success) {
    if (had_pose && was_tracking) {
      cam.T_world_cam_previous = cam.T_world_cam;
      cam.has_previous = true;
    } else {
      cam.has_previous = false;  // no motion to extrapolate across a gap
    }
    AcceptPose(s, c, r, corr, which);
    return;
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

void EstimatePoses(SystemState* s) {
  // A background bundle adjustment whose step has come corrects the map and the poses first.
  ApplyPendingBundleAdjustment(s);
  std::vector<int> unplaced;
  for (int c = 0; c < s->num_cameras(); ++c) {
    CameraSlot& cam = s->cameras[c];
    cam.static_inliers.clear();
    if (!cam.has_data) continue;
    const bool was_tracking = cam.state == CameraState::kTracking;
    const bool had_pose = cam.pose_valid;
    if (!was_tracking && !Register(s, c)) {
      cam.pose_valid = false;
      unplaced.push_back(c);
      continue;  // reason set by Register; the state stays
    }
    SolvePose(s, c, was_tracking, had_pose);
  }
  // Cameras the map could not place, from the cameras posed this step.
  if (s->options.place_min_scale_points <= 0) return;
  for (int c : unplaced) {
    for (int a = 0; a < s->num_cameras(); ++a) {
      const CameraSlot& ref = s->cameras[a];
      if (a == c || !ref.has_data || !ref.pose_valid || ref.state != CameraState::kTracking) {
        continue;
      }
      std::vector<PointId> created;
      if (!PlaceFromCamera(s, c, a, &created)) continue;
      SolvePose(s, c, false, false);
      if (s->cameras[c].pose_valid) {
        s->cameras[c].reason.clear();
        s->cameras[c].health.placed_from = a;
        s->grouper.Rejoin(c, a);
        break;
      }
      // A placement the pose solve refuses leaves no points behind.
      for (PointId id : created) s->points.erase(id);
      s->DropDanglingAssociations();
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
