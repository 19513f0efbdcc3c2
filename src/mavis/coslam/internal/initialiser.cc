// Initialisation from the cameras' overlapping first views (CoSLAM's InitMap): the camera pair
// with the most ORB matches, the essential matrix between them, the relative pose and the
// triangulated points; then, with known start poses, the metric world frame by scale + Kabsch,
// or (init_trust_known_relative_pose) the known relative pose directly.

#include <algorithm>
#include <vector>

#include <fmt/format.h>

#include "mavis/coslam/epipolar_matcher.h"
#include "mavis/coslam/internal/system_state.h"
#include "mavis/coslam/metric_alignment.h"
#include "mavis/features/matcher.h"
#include "mavis/geometry/bundle_adjustment.h"
#include "mavis/geometry/essential.h"
#include "mavis/geometry/triangulation.h"

namespace mavis::coslam::internal {
namespace {

struct PairMatches {
  int a = -1;
  int b = -1;
  std::vector<std::pair<int, int>> matches;  // (a's feature, b's)
};

struct NewPoint {
  int match = 0;  // into the matched pairs
  TriangulatedPoint point;
};

// Camera a at the origin, b at T_map_b a unit baseline away; the points' observations are
// x1/x2[match]. Points left above 2 px after the solve are dropped; the pose and points change
// only when the solve succeeds.
void RefineTwoView(double focal_a_px, double focal_b_px, double huber_px,
                   const std::vector<Eigen::Vector2d>& x1, const std::vector<Eigen::Vector2d>& x2,
                   SE3d* T_map_b, std::vector<NewPoint>* created) {
  BundleProblem problem;
  problem.T_cam_world = {SE3d(), T_map_b->inverse()};
  problem.pose_fixed = {1, 0};
  for (std::size_t k = 0; k < created->size(); ++k) {
    const NewPoint& np = (*created)[k];
    problem.points_world.push_back(np.point.point_world);
    problem.observations.push_back({0, static_cast<int>(k), x1[np.match], 1.0});
    problem.observations.push_back({1, static_cast<int>(k), x2[np.match], 1.0});
  }
  BundleOptions bo;
  bo.focal_px = 0.5 * (focal_a_px + focal_b_px);
  bo.huber_px = huber_px;
  bo.max_iterations = 20;
  bo.fix_gauge_if_free = false;
  const BundleReport report = AdjustBundle(&problem, bo);
  if (!report.success) return;
  const SE3d T_b = problem.T_cam_world[1].inverse();
  const double baseline = T_b.translation().norm();
  if (!(baseline > 1e-6)) return;
  *T_map_b = SE3d(T_b.rotation(), T_b.translation() / baseline);
  std::vector<NewPoint> kept;
  for (std::size_t k = 0; k < created->size(); ++k) {
    if (report.errors_px[2 * k] > 2.0 || report.errors_px[2 * k + 1] > 2.0) continue;
    NewPoint np = (*created)[k];
    np.point.point_world = problem.points_world[k] / baseline;
    np.point.covariance /= baseline * baseline;
    kept.push_back(np);
  }
  *created = std::move(kept);
}

}  // namespace

std::vector<std::pair<int, int>> MatchCamerasByDescriptor(const SystemState& s, int a, int b) {
  const CameraFeatures& fa = s.cameras[a].features;
  const CameraFeatures& fb = s.cameras[b].features;
  if (fa.descriptors.empty() || fb.descriptors.empty()) return {};
  features::MatchOptions mo;
  mo.max_ratio = s.options.descriptor_ratio;
  mo.mutual = true;
  mo.max_distance = s.options.max_descriptor_distance;
  std::vector<std::uint8_t> va(fa.size()), vb(fb.size());
  for (int i = 0; i < fa.size(); ++i) va[i] = fa.has_descriptor(i) && s.cameras[a].xn_ok[i];
  for (int i = 0; i < fb.size(); ++i) vb[i] = fb.has_descriptor(i) && s.cameras[b].xn_ok[i];
  std::vector<std::pair<int, int>> pairs;
  for (const features::Match& m : features::MatchBinary(fa.descriptors, fb.descriptors, mo, va, vb))
    pairs.emplace_back(m.query, m.train);
  return pairs;
}

std::vector<std::pair<int, int>> MatchCamerasAlongEpipolarLines(const SystemState& s, int a, int b,
                                                                const SE3d& T_world_a,
                                                                const SE3d& T_world_b) {
  const CameraSlot* cams[2] = {&s.cameras[a], &s.cameras[b]};
  EpipolarMatchSide side[2];
  std::vector<int> index[2];
  side[0].T_world_cam = T_world_a;
  side[1].T_world_cam = T_world_b;
  for (int k = 0; k < 2; ++k) {
    const CameraSlot& cam = *cams[k];
    side[k].focal_px = cam.focal_px;
    for (int i = 0; i < cam.features.size(); ++i) {
      if (!cam.xn_ok[i] || !cam.features.has_descriptor(i)) continue;
      index[k].push_back(i);
      side[k].xn.push_back(cam.xn[i]);
      side[k].descriptors.push_back(cam.features.descriptors.row(i));
    }
  }
  EpipolarMatchOptions mo;
  mo.band_px = 2.0 * s.options.init_max_epipolar_px;
  mo.max_distance = s.options.max_descriptor_distance;
  mo.max_ratio = s.options.descriptor_ratio;
  std::vector<std::pair<int, int>> pairs;
  for (const EpipolarMatch& m : coslam::MatchAlongEpipolarLines(side[0], side[1], mo))
    pairs.emplace_back(index[0][m.a], index[1][m.b]);
  return pairs;
}

bool TryInitialise(SystemState* s, std::string* reason) {
  const CoSlamOptions& o = s->options;
  PairMatches best;
  for (int a = 0; a < s->num_cameras(); ++a) {
    if (!s->cameras[a].has_data) continue;
    for (int b = a + 1; b < s->num_cameras(); ++b) {
      if (!s->cameras[b].has_data) continue;
      PairMatches m{a, b, MatchCamerasByDescriptor(*s, a, b)};
      if (m.matches.size() > best.matches.size()) best = std::move(m);
    }
  }
  if (best.a < 0 || static_cast<int>(best.matches.size()) < o.init_min_matches) {
    *reason = fmt::format("{} matches between the cameras' views, need {}", best.matches.size(),
                          o.init_min_matches);
    return false;
  }
  CameraSlot& ca = s->cameras[best.a];
  CameraSlot& cb = s->cameras[best.b];
  const auto match_along_epipolar_lines = [&](const SE3d& T_world_a, const SE3d& T_world_b) {
    return MatchCamerasAlongEpipolarLines(*s, best.a, best.b, T_world_a, T_world_b);
  };

  std::vector<std::pair<int, int>> pairs;
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<char> usable;  // per pair: in front of both cameras (when the pose says so)
  SE3d T_map_a, T_map_b;
  double baseline = 1.0;  // in map units
  Sim3d S_world_map;      // the metric world frame from the map's
  const bool known_both = ca.known_pose && cb.known_pose;
  if (known_both && o.init_trust_known_relative_pose) {
    // The known relative pose, no essential matrix: the features are matched along the known
    // epipolar lines and triangulated in the world frame (co_slam_options.h says when).
    T_map_a = *ca.known_pose;
    T_map_b = *cb.known_pose;
    s->initial_relative_pose_known = true;
    baseline = (T_map_a.translation() - T_map_b.translation()).norm();
    if (baseline < 1e-3) {
      *reason = fmt::format("the known start poses of cameras {} and {} are {:.4f} m apart", best.a,
                            best.b, baseline);
      return false;
    }
    pairs = match_along_epipolar_lines(T_map_a, T_map_b);
    if (static_cast<int>(pairs.size()) < o.init_min_points) {
      *reason = fmt::format(
          "{} matches along the epipolar lines of the known start poses, need {} (do the start "
          "poses agree with the images?)",
          pairs.size(), o.init_min_points);
      return false;
    }
    for (const auto& [i, j] : pairs) {
      x1.push_back(ca.xn[i]);
      x2.push_back(cb.xn[j]);
    }
    usable.assign(pairs.size(), 1);
  } else {
    EssentialOptions eo;
    eo.max_error_px = o.init_max_epipolar_px;
    eo.focal_px = 0.5 * (ca.focal_px + cb.focal_px);
    eo.ransac.seed = o.seed;
    const auto solve = [&](const std::vector<std::pair<int, int>>& candidates,
                           std::vector<Eigen::Vector2d>* y1, std::vector<Eigen::Vector2d>* y2,
                           EssentialResult* E, RelativePose* rel) {
      y1->clear();
      y2->clear();
      for (const auto& [i, j] : candidates) {
        y1->push_back(ca.xn[i]);
        y2->push_back(cb.xn[j]);
      }
      *E = EstimateEssential(*y1, *y2, eo);
      if (!E->success) return false;
      *rel = RecoverRelativePose(E->model, *y1, *y2, E->inlier_mask);
      return rel->success;
    };
    // Seeds from unconstrained descriptor matching, then every feature searched along the
    // epipolar lines of the seeds' relative pose: wide baselines leave few unconstrained matches.
    pairs = best.matches;
    EssentialResult E;
    RelativePose rel;
    if (!solve(pairs, &x1, &x2, &E, &rel) || E.num_inliers < o.init_min_matches / 2) {
      *reason = fmt::format("essential matrix from {} matches: {} ({} inliers)", pairs.size(),
                            E.success ? "too few inliers" : E.message, E.num_inliers);
      return false;
    }
    std::vector<std::pair<int, int>> more = match_along_epipolar_lines(SE3d(), rel.T_2_1.inverse());
    if (more.size() > static_cast<std::size_t>(E.num_inliers)) {
      std::vector<Eigen::Vector2d> y1, y2;
      EssentialResult E2;
      RelativePose rel2;
      if (solve(more, &y1, &y2, &E2, &rel2) && E2.num_inliers > E.num_inliers) {
        pairs = std::move(more);
        x1 = std::move(y1);
        x2 = std::move(y2);
        E = std::move(E2);
        rel = std::move(rel2);
      }
    }
    if (E.num_inliers < o.init_min_points) {
      *reason =
          fmt::format("essential matrix: {} inliers, need {}", E.num_inliers, o.init_min_points);
      return false;
    }
    // Map frame: camera a at the origin, unit baseline (metric only with known poses of both).
    T_map_b = rel.T_2_1.inverse();
    usable = rel.in_front_mask;
  }
  const std::vector<SE3d> T_cam_map = {T_map_a.inverse(), T_map_b.inverse()};

  TriangulationOptions to;
  to.focal_px = 0.5 * (ca.focal_px + cb.focal_px);
  to.min_angle_deg = o.init_min_angle_deg;
  to.max_error_px = o.triangulation_max_error_px;
  std::vector<NewPoint> created;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!usable[k]) continue;
    const std::vector<Eigen::Vector2d> obs = {x1[k], x2[k]};
    TriangulatedPoint p = TriangulatePoint(T_cam_map, obs, to);
    // Distances from camera a in baselines: the limits scale with the baseline.
    const double distance = (p.point_world - T_map_a.translation()).norm() / baseline;
    if (p.ok() && distance > 0.05 && distance < 40.0) {
      created.push_back({static_cast<int>(k), p});
    }
  }
  if (static_cast<int>(created.size()) < o.init_min_points) {
    *reason = fmt::format("{} points triangulated from the first views, need {}", created.size(),
                          o.init_min_points);
    return false;
  }

  if (!(known_both && o.init_trust_known_relative_pose)) {
    // The essential matrix's pose is a RANSAC fit: a two-view bundle adjustment with camera a
    // held refines it (the scale's one free direction the solver leaves alone; the baseline is
    // put back to its length after). On the rendered arena pair the baseline direction goes
    // from 0.95 to 0.13 deg off; the rotation stays 0.95 deg off (a small overlap, where the
    // two trade), which bundle adjustment corrects later (bundle_stage.cc). Then the relative
    // pose of the images takes the frame and scale of the known poses.
    RefineTwoView(ca.focal_px, cb.focal_px, o.ba_huber_px, x1, x2, &T_map_b, &created);
    if (known_both) {
      const std::vector<SE3d> map_poses = {T_map_a, T_map_b};
      const std::vector<SE3d> world_poses = {*ca.known_pose, *cb.known_pose};
      const MetricAlignment align = AlignStartPoses(map_poses, world_poses);
      if (!align.ok) {
        *reason = "metric alignment to the start poses: " + align.reason;
        return false;
      }
      S_world_map = align.S_world_map;
    }
  }
  const Eigen::Matrix3d sR = S_world_map.scale() * S_world_map.rotation().matrix();
  ca.T_world_cam = S_world_map.TransformPose(T_map_a);
  cb.T_world_cam = S_world_map.TransformPose(T_map_b);
  for (CameraSlot* c : {&ca, &cb}) {
    c->pose_valid = true;
    c->state = CameraState::kTracking;
    c->reason.clear();
    c->failed_frames = 0;
    c->covariance.setZero();
  }
  for (const NewPoint& np : created) {
    const auto& [ia, ib] = pairs[np.match];
    PointEstimate e;
    e.p_world = S_world_map * np.point.point_world;
    e.covariance = sR * np.point.covariance * sR.transpose();
    // Both views are of one instant: nothing tells static from moving yet. Static, as CoSLAM;
    // points on a moving object fail the pose gate within a few steps and are re-classified.
    const PointId id = s->AddPoint(e, MapPointState::kStatic);
    MapPoint& p = s->points.at(id);
    p.descriptor = ca.features.descriptors.row(ia).clone();
    ca.tracks[ca.features.track_ids[ia]].point = id;
    cb.tracks[cb.features.track_ids[ib]].point = id;
  }
  return true;
}

}  // namespace mavis::coslam::internal
