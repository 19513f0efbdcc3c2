// New map points (CoSLAM's genNewMapPoints, thesis notes 3.2 step 8): inter-camera points from
// unmapped features matched along epipolar lines between the tracking cameras of one group and
// triangulated from both views of this step; intra-camera points from long unmapped tracks of
// one camera triangulated over time. A track the epipolar test calls dynamic is never mapped
// over time (its views are of different 3D points); an inter-camera point whose tracks are all
// dynamic starts as dynamic, otherwise as uncertain until classification has seen it.

#include <algorithm>
#include <cmath>
#include <vector>

#include "mavis/coslam/epipolar_matcher.h"
#include "mavis/coslam/internal/system_state.h"
#include "mavis/geometry/triangulation.h"

namespace mavis::coslam::internal {
namespace {

DynamicCheckVerdict TrackVerdict(const SystemState& s, const TrackRecord& r) {
  const std::vector<TrackObservation> obs(r.history.begin(), r.history.end());
  return CheckDynamicTrack(obs, s.camera_ptrs, s.options.dynamic_check, s.after_merge()).verdict;
}

bool Mappable(const CameraSlot& cam, int i, int min_age_frames) {
  if (!cam.xn_ok[i] || !cam.features.has_descriptor(i)) return false;
  const TrackRecord& r = cam.tracks.at(cam.features.track_ids[i]);
  return r.point == kInvalidPointId && static_cast<int>(r.history.size()) >= min_age_frames;
}

bool Ready(const CameraSlot& cam) {
  return cam.has_data && cam.pose_valid && cam.state == CameraState::kTracking;
}

bool CanMap(const CameraSlot& cam, int max_points) {
  return Ready(cam) && cam.health.num_mapped < max_points;
}

void MapInterCamera(SystemState* s, int ca, int cb, MapCounts* counts) {
  const CoSlamOptions& o = s->options;
  CameraSlot& a = s->cameras[ca];
  CameraSlot& b = s->cameras[cb];
  // Tracks must be old enough for the epipolar test to have judged them.
  const int min_age = o.dynamic_check.min_frames;
  EpipolarMatchSide side[2];
  std::vector<int> index[2];
  CameraSlot* cams[2] = {&a, &b};
  for (int k = 0; k < 2; ++k) {
    side[k].T_world_cam = cams[k]->T_world_cam;
    side[k].focal_px = cams[k]->focal_px;
    for (int i = 0; i < cams[k]->features.size(); ++i) {
      if (!Mappable(*cams[k], i, min_age)) continue;
      index[k].push_back(i);
      side[k].xn.push_back(cams[k]->xn[i]);
      side[k].descriptors.push_back(cams[k]->features.descriptors.row(i));
    }
  }
  EpipolarMatchOptions mo;
  mo.band_px = o.epipolar_band_px;
  mo.max_distance = o.max_descriptor_distance;
  mo.max_ratio = o.descriptor_ratio;
  const std::vector<EpipolarMatch> matches = MatchAlongEpipolarLines(side[0], side[1], mo);

  TriangulationOptions to;
  to.focal_px = 0.5 * (a.focal_px + b.focal_px);
  to.min_angle_deg = o.triangulation_min_angle_deg;
  to.max_error_px = o.triangulation_max_error_px;
  const std::vector<SE3d> T_cam_world = {a.T_world_cam.inverse(), b.T_world_cam.inverse()};
  for (const EpipolarMatch& m : matches) {
    const int ia = index[0][m.a];
    const int ib = index[1][m.b];
    const std::vector<Eigen::Vector2d> xn = {a.xn[ia], b.xn[ib]};
    const TriangulatedPoint t = TriangulatePoint(T_cam_world, xn, to);
    if (!t.ok() || !PlausiblePoint(o, t.point_world, T_cam_world, o.triangulation_min_angle_deg)) {
      continue;
    }
    TrackRecord& ra = a.tracks.at(a.features.track_ids[ia]);
    TrackRecord& rb = b.tracks.at(b.features.track_ids[ib]);
    const int num_dynamic = (TrackVerdict(*s, ra) == DynamicCheckVerdict::kDynamic) +
                            (TrackVerdict(*s, rb) == DynamicCheckVerdict::kDynamic);
    PointEstimate e{t.point_world, t.covariance};
    const PointId id =
        s->AddPoint(e, num_dynamic == 2 ? MapPointState::kDynamic : MapPointState::kUncertain);
    MapPoint& p = s->points.at(id);
    p.descriptor = a.features.descriptors.row(ia).clone();
    // The tracks' pasts become the point's: the static test needs earlier views.
    for (const std::deque<TrackObservation>* h : {&ra.history, &rb.history}) {
      p.history.insert(p.history.end(), h->begin(), h->end());
    }
    std::sort(
        p.history.begin(), p.history.end(),
        [](const TrackObservation& x, const TrackObservation& y) { return x.frame < y.frame; });
    ra.point = id;
    rb.point = id;
    ++counts->num_created;
  }
}

void MapIntraCamera(SystemState* s, int c, MapCounts* counts) {
  const CoSlamOptions& o = s->options;
  CameraSlot& cam = s->cameras[c];
  TriangulationOptions to;
  to.focal_px = cam.focal_px;
  to.min_angle_deg = o.intra_min_angle_deg;
  to.max_error_px = o.triangulation_max_error_px;
  for (int i = 0; i < cam.features.size(); ++i) {
    if (!Mappable(cam, i, o.intra_min_track_frames)) continue;
    TrackRecord& r = cam.tracks.at(cam.features.track_ids[i]);
    const TrackObservation& first = r.history.front();
    const TrackObservation& last = r.history.back();
    // Cheap parallax test before the triangulation.
    Eigen::Vector3d ray_first, ray_last;
    if (!cam.model->Unproject(first.uv, &ray_first) || !cam.model->Unproject(last.uv, &ray_last)) {
      continue;
    }
    const Eigen::Vector3d d0 = first.T_world_cam.rotation() * ray_first.normalized();
    const Eigen::Vector3d d1 = last.T_world_cam.rotation() * ray_last.normalized();
    const double angle_deg = std::acos(std::clamp(d0.dot(d1), -1.0, 1.0)) * 180.0 / M_PI;
    if (angle_deg < o.intra_min_angle_deg) continue;
    if (TrackVerdict(*s, r) != DynamicCheckVerdict::kStatic) continue;
    std::vector<SE3d> T_cam_world;
    std::vector<Eigen::Vector2d> xn;
    const std::size_t n = r.history.size();
    for (std::size_t k : {std::size_t{0}, n / 2, n - 1}) {
      Eigen::Vector3d ray;
      if (!cam.model->Unproject(r.history[k].uv, &ray)) continue;
      T_cam_world.push_back(r.history[k].T_world_cam.inverse());
      xn.push_back(ray.head<2>() / ray.z());
    }
    const TriangulatedPoint t = TriangulatePoint(T_cam_world, xn, to);
    if (!t.ok() || !PlausiblePoint(o, t.point_world, T_cam_world, o.intra_min_angle_deg)) continue;
    const PointId id = s->AddPoint({t.point_world, t.covariance}, MapPointState::kStatic);
    MapPoint& p = s->points.at(id);
    p.descriptor = cam.features.descriptors.row(i).clone();
    p.history = r.history;
    r.point = id;
    RecordPastObservations(s, id, p.history);
    // A static point from now on: this step's record (built after mapping) holds its view too.
    cam.static_inliers.emplace_back(id, i);
    ++counts->num_created;
  }
}

}  // namespace

void MapNewPoints(SystemState* s, MapCounts* counts) {
  const int max_points = s->options.max_points_per_camera;
  for (const CameraGroup& g : s->groups.groups) {
    for (std::size_t i = 0; i < g.cameras.size(); ++i) {
      for (std::size_t j = i + 1; j < g.cameras.size(); ++j) {
        const int a = g.cameras[i], b = g.cameras[j];
        if (!Ready(s->cameras[a]) || !Ready(s->cameras[b])) continue;
        if (!CanMap(s->cameras[a], max_points) && !CanMap(s->cameras[b], max_points)) continue;
        MapInterCamera(s, a, b, counts);
      }
    }
  }
  for (int c = 0; c < s->num_cameras(); ++c) {
    if (CanMap(s->cameras[c], max_points)) MapIntraCamera(s, c, counts);
  }
}

}  // namespace mavis::coslam::internal
