#include "mavis/coslam/internal/map_merge.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <limits>
#include <set>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/coslam/camera_pose_estimator.h"
#include "mavis/features/matcher.h"
#include "mavis/geometry/pnp.h"

namespace mavis::coslam {

void MapMergeOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(detect_interval, 1);
  MAVIS_CHECK_OPTION_GE(max_descriptor_distance, 0);
  MAVIS_CHECK_OPTION_LE(max_descriptor_distance, 256);
  MAVIS_CHECK_OPTION_GT(descriptor_ratio, 0.0);
  MAVIS_CHECK_OPTION_GT(pnp_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(pnp_iterations, 1);
  MAVIS_CHECK_OPTION_GE(min_inliers, 4);
  MAVIS_CHECK_OPTION_GE(min_scale_pairs, 1);
  MAVIS_CHECK_OPTION_GE(max_scale_change, 0.0);
  MAVIS_CHECK_OPTION_GE(fuse_radius_m, 0.0);
  MAVIS_CHECK_OPTION_GE(fuse_radius_ratio, 0.0);
}

std::vector<std::pair<int, int>> FindDuplicatesByProximity(
    std::span<const Eigen::Vector3d> points_a, const cv::Mat& descriptors_a,
    std::span<const Eigen::Vector3d> points_b, const cv::Mat& descriptors_b,
    std::span<const double> radius_m, int max_descriptor_distance) {
  MAVIS_CHECK(descriptors_a.rows == static_cast<int>(points_a.size()) &&
                  descriptors_b.rows == static_cast<int>(points_b.size()) &&
                  radius_m.size() == points_b.size(),
              "duplicates: sizes do not agree");
  struct Candidate {
    double distance;
    int a, b;
  };
  std::vector<Candidate> candidates;
  for (std::size_t j = 0; j < points_b.size(); ++j) {
    const double r2 = radius_m[j] * radius_m[j];
    for (std::size_t i = 0; i < points_a.size(); ++i) {
      const double d2 = (points_a[i] - points_b[j]).squaredNorm();
      if (d2 >= r2) continue;
      if (features::HammingDistance(descriptors_a, static_cast<int>(i), descriptors_b,
                                    static_cast<int>(j)) > max_descriptor_distance) {
        continue;
      }
      candidates.push_back({std::sqrt(d2), static_cast<int>(i), static_cast<int>(j)});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.distance != y.distance ? x.distance < y.distance
                                    : std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
  });
  std::vector<char> used_a(points_a.size(), 0), used_b(points_b.size(), 0);
  std::vector<std::pair<int, int>> out;
  for (const Candidate& c : candidates) {
    if (used_a[c.a] || used_b[c.b]) continue;
    used_a[c.a] = used_b[c.b] = 1;
    out.emplace_back(c.a, c.b);
  }
  return out;
}

namespace internal {
namespace {

std::uint32_t CameraMask(const std::vector<int>& cameras) {
  std::uint32_t m = 0;
  for (int c : cameras) m |= 1u << c;
  return m;
}

// One camera's current features on static map points with a descriptor.
struct MappedFeatures {
  cv::Mat descriptors;
  std::vector<PointId> points;
  std::vector<Eigen::Vector2d> uv;
};

MappedFeatures Collect(const SystemState& s, int camera) {
  MappedFeatures out;
  const CameraSlot& cam = s.cameras[camera];
  if (!cam.has_data || !cam.pose_valid) return out;
  // Ascending feature index: deterministic (the track map is unordered).
  std::vector<std::pair<int, PointId>> items;
  for (const auto& [track_id, r] : cam.tracks) {
    if (r.feature_index < 0 || r.point == kInvalidPointId) continue;
    if (!cam.features.has_descriptor(r.feature_index)) continue;
    auto it = s.points.find(r.point);
    if (it == s.points.end() || it->second.machine.state() != MapPointState::kStatic) continue;
    items.emplace_back(r.feature_index, r.point);
  }
  std::sort(items.begin(), items.end());
  for (const auto& [fi, id] : items) {
    out.descriptors.push_back(cam.features.descriptors.row(fi));
    out.points.push_back(id);
    out.uv.push_back(cam.features.uv_px[fi]);
  }
  return out;
}

double HullRatio(const std::vector<Eigen::Vector2d>& uv, const CameraModel& model) {
  if (uv.size() < 3) return 0.0;
  std::vector<cv::Point2f> pts, hull;
  for (const Eigen::Vector2d& p : uv)
    pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  cv::convexHull(pts, hull);
  return std::clamp(cv::contourArea(hull) / (static_cast<double>(model.width()) * model.height()),
                    0.0, 1.0);
}

bool InImage(const CameraModel& model, const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv) {
  return model.Project(p_cam, uv) && uv->x() >= 0.0 && uv->y() >= 0.0 && uv->x() < model.width() &&
         uv->y() < model.height();
}

void MovePose(const Sim3d& S, SE3d* T) { *T = S.TransformPose(*T); }

double AngleDeg(const SO3d& R) { return R.Log().norm() * 180.0 / M_PI; }

}  // namespace

MapMerger::MapMerger(const MapMergeOptions& options) : options_(options) { options_.Check(); }

void MapMerger::Observe(const SystemState& s) {
  for (const auto& [id, p] : s.points) {
    if (p.seen_cameras.empty()) continue;
    std::uint32_t& mask = observers_[id];
    for (int c : p.seen_cameras) mask |= 1u << c;
    num_observations_[id] += static_cast<int>(p.seen_cameras.size());
  }
  if (s.frame % 100 == 0) {  // forget erased points
    std::erase_if(observers_, [&](const auto& kv) { return !s.points.contains(kv.first); });
    std::erase_if(num_observations_, [&](const auto& kv) { return !s.points.contains(kv.first); });
  }
}

CrossGroupEvidence MapMerger::Match(const SystemState& s, int camera_a, int camera_b) const {
  CrossGroupEvidence e;
  const MappedFeatures fa = Collect(s, camera_a);
  const CameraSlot& cb = s.cameras[camera_b];
  if (fa.points.empty() || !cb.has_data || !cb.pose_valid || cb.features.descriptors.empty()) {
    e.reason = "no mapped features on one side or no descriptors on the other";
    return e;
  }
  // b's static point per feature (the scale and the pairs to fuse), and its usable rows.
  const int nb = cb.features.size();
  std::vector<PointId> point_of_b(nb, kInvalidPointId);
  for (const auto& [track_id, r] : cb.tracks) {
    if (r.feature_index < 0 || r.point == kInvalidPointId) continue;
    auto it = s.points.find(r.point);
    if (it != s.points.end() && it->second.machine.state() == MapPointState::kStatic)
      point_of_b[r.feature_index] = r.point;
  }
  std::vector<std::uint8_t> valid_b(nb);
  for (int j = 0; j < nb; ++j) valid_b[j] = cb.features.has_descriptor(j) ? 1 : 0;

  features::MatchOptions mo;
  mo.max_ratio = options_.descriptor_ratio;
  mo.mutual = true;
  mo.max_distance = options_.max_descriptor_distance;
  std::vector<Eigen::Vector2d> xn;
  std::vector<Eigen::Vector3d> pts;
  std::vector<std::pair<int, int>> rows;  // (row of fa, feature of b)
  for (const features::Match& m :
       features::MatchBinary(fa.descriptors, cb.features.descriptors, mo, {}, valid_b)) {
    if (point_of_b[m.train] == fa.points[m.query]) continue;  // shared: the grouping counts it
    Eigen::Vector3d x;
    if (!cb.model->Unproject(cb.features.uv_px[m.train], &x)) continue;
    xn.push_back(x.head<2>() / x.z());
    pts.push_back(s.points.at(fa.points[m.query]).estimate.p_world);
    rows.emplace_back(m.query, m.train);
  }
  e.num_candidates = static_cast<int>(rows.size());
  if (e.num_candidates < options_.min_inliers) {
    e.reason =
        fmt::format("{} descriptor matches, need {}", e.num_candidates, options_.min_inliers);
    return e;
  }
  PnpOptions pnp;
  pnp.focal_px = MeanFocalPx(*cb.model);
  pnp.max_error_px = options_.pnp_error_px;
  pnp.min_inliers = options_.min_inliers;
  pnp.ransac.max_iterations = options_.pnp_iterations;
  pnp.ransac.seed = options_.seed;
  const PnpResult p = EstimatePnp(xn, pts, pnp);
  if (!p.success) {
    e.reason = fmt::format("PnP on {} matches: {}", e.num_candidates, p.message);
    return e;
  }
  const SE3d T_camb_bworld = cb.T_world_cam.inverse();
  std::vector<double> ratios;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (!p.inlier_mask[k]) continue;
    const auto [row, feature] = rows[k];
    const PointId pb = point_of_b[feature];
    if (pb == kInvalidPointId) continue;
    e.pairs.emplace_back(fa.points[row], pb);
    const double z_a = (p.T_cam_world * pts[k]).z();
    const double z_b = (T_camb_bworld * s.points.at(pb).estimate.p_world).z();
    if (z_a > 0.0 && z_b > 0.0) ratios.push_back(z_a / z_b);
  }
  double scale = 1.0;
  if (options_.with_scale && static_cast<int>(ratios.size()) >= options_.min_scale_pairs) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    scale = ratios[ratios.size() / 2];
  }
  if (std::abs(std::log(scale)) > std::log1p(options_.max_scale_change)) {
    e.reason = fmt::format("implausible scale {:.3f} between the groups", scale);
    return e;
  }
  // Camera b stays where PnP put it; its group's map scales about it.
  e.S_a_b = Sim3d(p.T_cam_world.inverse()) * Sim3d(scale, SO3d(), Eigen::Vector3d::Zero()) *
            Sim3d(T_camb_bworld);
  e.ok = true;
  e.num_inliers = p.num_inliers;
  e.rms_px = p.rms_error_px;
  // The view overlap as the grouping will see it once the maps are one: a's mapped features
  // whose points camera b (where PnP put it) sees, as a hull in both images. Only a's map counts:
  // b's group has often not mapped the overlap yet (it enters b's view last), and the hull of the
  // inliers alone would be far smaller (descriptors match on a fraction of a view).
  std::vector<Eigen::Vector2d> seen_in_a, seen_in_b;
  for (std::size_t row = 0; row < fa.points.size(); ++row) {
    Eigen::Vector2d uv;
    if (InImage(*cb.model, p.T_cam_world * s.points.at(fa.points[row]).estimate.p_world, &uv)) {
      seen_in_a.push_back(fa.uv[row]);
      seen_in_b.push_back(uv);
    }
  }
  e.area_ratio =
      std::min(HullRatio(seen_in_a, *s.cameras[camera_a].model), HullRatio(seen_in_b, *cb.model));
  return e;
}

CrossGroupEvidence MapMerger::MatchBothWays(const SystemState& s, int camera_a,
                                            int camera_b) const {
  CrossGroupEvidence ab = Match(s, camera_a, camera_b);
  CrossGroupEvidence ba = Match(s, camera_b, camera_a);
  if (!ba.ok || (ab.ok && ab.num_inliers >= ba.num_inliers)) return ab;
  ba.S_a_b = ba.S_a_b.inverse();
  for (auto& [x, y] : ba.pairs) std::swap(x, y);
  return ba;
}

void MapMerger::AddEvidence(const SystemState& s, CameraOverlap* overlap) {
  if (!options_.detect_across_groups || s.groups.group_of_camera.empty()) return;
  const int n = s.num_cameras();
  const std::vector<int>& group = s.groups.group_of_camera;
  if (s.frame - last_detection_frame_ >= options_.detect_interval) {
    last_detection_frame_ = s.frame;
    evidence_.clear();
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        if (group[a] == group[b]) continue;
        CrossGroupEvidence e = MatchBothWays(s, a, b);
        if (e.ok) evidence_[{a, b}] = std::move(e);
      }
    }
  }
  for (const auto& [ab, e] : evidence_) {
    const auto [a, b] = ab;
    if (group[a] == group[b]) continue;
    const int shared = std::max(overlap->shared_points(a, b), e.num_inliers);
    overlap->shared_points(a, b) = overlap->shared_points(b, a) = shared;
    const double area = std::max(overlap->area_ratio(a, b), e.area_ratio);
    overlap->area_ratio(a, b) = overlap->area_ratio(b, a) = area;
  }
}

std::vector<MapMergeReport> MapMerger::OnGroups(SystemState* s,
                                                const CameraGroupingResult& previous) {
  std::vector<MapMergeReport> reports;
  for (const GroupEvent& e : s->groups.events) {
    if (e.kind == GroupEvent::Kind::kSplit) {
      observers_.clear();
      last_split_frame_ = s->frame;
      continue;
    }
    if (!options_.merge_maps) continue;
    // The old groups' cameras; the reference has most cameras, ties: the kept id.
    std::vector<std::pair<int, std::vector<int>>> olds;  // (id, cameras)
    for (int id : e.from_group_ids) {
      for (const CameraGroup& g : previous.groups) {
        if (g.id == id) olds.emplace_back(id, g.cameras);
      }
    }
    if (olds.size() < 2) continue;
    const int kept = e.to_group_ids.empty() ? -1 : e.to_group_ids.front();
    std::stable_sort(olds.begin(), olds.end(), [&](const auto& x, const auto& y) {
      if (x.second.size() != y.second.size()) return x.second.size() > y.second.size();
      return (x.first == kept) > (y.first == kept);
    });
    std::vector<int> reference = olds.front().second;
    for (std::size_t k = 1; k < olds.size(); ++k) {
      reports.push_back(Merge(s, reference, olds[k].second));
      reference.insert(reference.end(), olds[k].second.begin(), olds[k].second.end());
      std::sort(reference.begin(), reference.end());
    }
  }
  if (!reports.empty()) evidence_.clear();
  return reports;
}

MapMergeReport MapMerger::Merge(SystemState* s, const std::vector<int>& reference,
                                const std::vector<int>& other) {
  MapMergeReport report;
  report.frame = s->frame;
  report.reference_cameras = reference;
  report.moved_cameras = other;

  // The best-supported camera pair between the groups gives the correction.
  CrossGroupEvidence best;
  for (int a : reference) {
    for (int b : other) {
      CrossGroupEvidence e = MatchBothWays(*s, a, b);
      if (!e.ok && best.reason.empty()) best.reason = e.reason;
      if (e.ok && (!best.ok || e.num_inliers > best.num_inliers)) {
        best = std::move(e);
        report.camera_in_reference = a;
        report.camera_in_other = b;
      }
    }
  }
  report.num_candidates = best.num_candidates;
  const std::uint32_t other_mask = CameraMask(other);
  std::vector<PointId> moved;
  if (best.ok) {
    const Sim3d& S = best.S_a_b;
    report.applied_correction = true;
    report.S_ref_other = S;
    report.num_inliers = best.num_inliers;
    report.num_scale_pairs = static_cast<int>(best.pairs.size());
    report.pnp_rms_px = best.rms_px;
    report.correction_scale = S.scale();
    report.correction_rotation_deg = AngleDeg(S.rotation());
    const Eigen::Matrix3d sR = S.scale() * S.rotation().matrix();
    // Points the other group alone observed since the last split.
    for (auto& [id, p] : s->points) {
      auto it = observers_.find(id);
      if (it == observers_.end() || it->second == 0 || (it->second & ~other_mask) != 0) continue;
      if (p.birth_frame < last_split_frame_) continue;
      p.estimate.p_world = S * p.estimate.p_world;
      p.estimate.covariance = sR * p.estimate.covariance * sR.transpose();
      p.previous_dynamic_position = S * p.previous_dynamic_position;
      moved.push_back(id);
    }
    report.num_moved_points = static_cast<int>(moved.size());
    // The other group's poses, wherever they are kept.
    double shift = 0.0;
    for (int c : other) {
      CameraSlot& cam = s->cameras[c];
      const Eigen::Vector3d before = cam.T_world_cam.translation();
      MovePose(S, &cam.T_world_cam);
      shift += (cam.T_world_cam.translation() - before).norm();
      MovePose(S, &cam.T_world_cam_previous);
      for (auto& [track_id, r] : cam.tracks) {
        for (TrackObservation& obs : r.history) MovePose(S, &obs.T_world_cam);
      }
    }
    report.correction_translation_m = shift / static_cast<double>(other.size());
    for (auto& [id, p] : s->points) {
      for (TrackObservation& obs : p.history) {
        if ((other_mask >> obs.camera_index) & 1u) MovePose(S, &obs.T_world_cam);
      }
    }
    for (FrameRecord& rec : s->records) {
      for (int c : other) MovePose(S, &rec.T_world_cam[c]);
    }
  } else {
    report.reason = best.reason;
  }

  // Fusion: the inlier features both groups had mapped, then the closest pairs left after the
  // correction.
  std::set<PointId> gone;
  const auto fuse = [&](PointId ref_point, PointId other_point) {
    if (gone.contains(ref_point) || gone.contains(other_point)) return false;
    if (!s->points.contains(ref_point) || !s->points.contains(other_point)) return false;
    const int n_ref = num_observations_[ref_point], n_other = num_observations_[other_point];
    const PointId keep = n_ref >= n_other ? ref_point : other_point;
    const PointId drop = keep == ref_point ? other_point : ref_point;
    // A camera that sees both now sees two features: not one point.
    for (const CameraSlot& cam : s->cameras) {
      bool has_keep = false, has_drop = false;
      for (const auto& [track_id, r] : cam.tracks) {
        if (r.feature_index < 0) continue;
        has_keep = has_keep || r.point == keep;
        has_drop = has_drop || r.point == drop;
      }
      if (has_keep && has_drop) return false;
    }
    if (keep == other_point) {
      // The kept point takes the reference position: the other group's copy is the drifted one.
      MapPoint& k = s->points.at(keep);
      k.estimate = s->points.at(drop).estimate;
    }
    Fuse(s, keep, drop);
    gone.insert(drop);
    return true;
  };
  for (const auto& [ref_point, other_point] : best.pairs)
    report.num_fused += fuse(ref_point, other_point);
  {
    std::set<PointId> moved_set(moved.begin(), moved.end());
    std::vector<PointId> ids_a, ids_b;
    std::vector<Eigen::Vector3d> pa, pb;
    std::vector<double> radius;
    cv::Mat da, db;
    for (const auto& [id, p] : s->points) {
      if (p.machine.state() != MapPointState::kStatic || p.descriptor.empty()) continue;
      auto it = observers_.find(id);
      const std::uint32_t mask = it == observers_.end() ? 0u : it->second;
      if (moved_set.contains(id) || (!best.ok && mask != 0 && (mask & ~other_mask) == 0)) {
        double depth = std::numeric_limits<double>::infinity();
        for (int c : other) {
          depth = std::min(depth,
                           (p.estimate.p_world - s->cameras[c].T_world_cam.translation()).norm());
        }
        ids_b.push_back(id);
        pb.push_back(p.estimate.p_world);
        db.push_back(p.descriptor);
        radius.push_back(options_.fuse_radius_m + options_.fuse_radius_ratio * depth);
      } else if ((mask & other_mask) == 0) {
        ids_a.push_back(id);
        pa.push_back(p.estimate.p_world);
        da.push_back(p.descriptor);
      }
    }
    if (!ids_a.empty() && !ids_b.empty()) {
      for (const auto& [i, j] :
           FindDuplicatesByProximity(pa, da, pb, db, radius, options_.max_descriptor_distance)) {
        if (fuse(ids_a[i], ids_b[j])) {
          ++report.num_fused;
          ++report.num_fused_proximity;
        }
      }
    }
  }
  return report;
}

void MapMerger::Fuse(SystemState* s, PointId keep, PointId drop) {
  MapPoint& k = s->points.at(keep);
  MapPoint& d = s->points.at(drop);
  for (CameraSlot& cam : s->cameras) {
    for (auto& [track_id, r] : cam.tracks) {
      if (r.point == drop) r.point = keep;
    }
    for (auto& [id, fi] : cam.static_inliers) {
      if (id == drop) id = keep;
    }
  }
  for (FrameRecord& rec : s->records) {
    for (auto& obs : rec.observations) {
      for (auto& [id, xn] : obs) {
        if (id == drop) id = keep;
      }
    }
  }
  // Observations, oldest first, as the classification and the dynamic check expect.
  std::deque<TrackObservation> history;
  std::merge(k.history.begin(), k.history.end(), d.history.begin(), d.history.end(),
             std::back_inserter(history), [](const TrackObservation& x, const TrackObservation& y) {
               return x.frame < y.frame;
             });
  k.history = std::move(history);
  for (std::size_t i = 0; i < d.seen_cameras.size(); ++i) {
    if (std::find(k.seen_cameras.begin(), k.seen_cameras.end(), d.seen_cameras[i]) !=
        k.seen_cameras.end()) {
      continue;
    }
    k.seen_cameras.push_back(d.seen_cameras[i]);
    k.seen_uv.push_back(d.seen_uv[i]);
    ++k.num_cameras_now;
  }
  k.last_seen_frame = std::max(k.last_seen_frame, d.last_seen_frame);
  k.birth_frame = std::min(k.birth_frame, d.birth_frame);
  if (k.descriptor.empty()) k.descriptor = d.descriptor;
  num_observations_[keep] += num_observations_[drop];
  observers_[keep] |= observers_[drop];
  num_observations_.erase(drop);
  observers_.erase(drop);
  s->ErasePoint(drop);
}

}  // namespace internal
}  // namespace mavis::coslam
