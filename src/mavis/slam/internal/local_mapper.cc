#include "mavis/slam/internal/local_mapper.h"

#include <algorithm>
#include <iterator>
#include <unordered_map>

#include "mavis/geometry/triangulation.h"

namespace mavis::slam::internal {
namespace {

// Earlier keyframes searched for views of a new track: tracks rarely outlive this many.
constexpr int kTriangulationKeyframes = 12;

}  // namespace

LocalMapper::LocalMapper(const SlamOptions& options, double focal_px)
    : options_(options), focal_px_(focal_px) {}

int LocalMapper::Triangulate(Map* map, KeyframeId id) const {
  Keyframe* kf = map->FindKeyframe(id);
  if (kf == nullptr) return 0;
  std::vector<Keyframe*> earlier;
  for (auto it = std::make_reverse_iterator(map->keyframes.find(id));
       it != map->keyframes.rend() && static_cast<int>(earlier.size()) < kTriangulationKeyframes;
       ++it) {
    earlier.push_back(&it->second);
  }
  if (earlier.empty()) return 0;

  TriangulationOptions tri;
  tri.focal_px = focal_px_;
  tri.sigma_px = options_.triangulation_sigma_px;
  tri.min_angle_deg = options_.triangulation_min_angle_deg;
  tri.max_error_px = options_.triangulation_max_error_px;
  const SE3d T_cam_map = kf->T_map_cam.inverse();

  int created = 0;
  std::vector<SE3d> poses;
  std::vector<Eigen::Vector2d> xs;
  std::vector<std::pair<Keyframe*, int>> views;
  for (int i = 0; i < static_cast<int>(kf->observations.size()); ++i) {
    const KeyframeObservation& obs = kf->observations[i];
    if (obs.point_id != kInvalidMapPointId) continue;
    poses.assign(1, T_cam_map);
    xs.assign(1, obs.xn);
    views.assign(1, {kf, i});
    for (Keyframe* other : earlier) {
      const int j = other->FindTrack(obs.track_id);
      if (j < 0 || other->observations[j].point_id != kInvalidMapPointId) continue;
      poses.push_back(other->T_map_cam.inverse());
      xs.push_back(other->observations[j].xn);
      views.emplace_back(other, j);
    }
    if (views.size() < 2) continue;
    const TriangulatedPoint p = TriangulatePoint(poses, xs, tri);
    if (!p.ok()) continue;
    MapPoint point;
    point.id = map->next_point_id++;
    point.point_map = p.point_world;
    point.covariance = p.covariance;
    point.first_seen_ns = views.back().first->t_ns;
    point.grey = views.back().first->observations[views.back().second].grey;
    for (const auto& [view_kf, index] : views) {
      view_kf->observations[index].point_id = point.id;
      point.observations.push_back({view_kf->id, index});
    }
    map->new_track_points.emplace_back(obs.track_id, point.id);
    map->points.emplace(point.id, std::move(point));
    ++created;
  }
  return created;
}

std::optional<BundleJob> LocalMapper::PrepareBundle(const Map& map) const {
  const int n = static_cast<int>(map.keyframes.size());
  if (n < 2) return std::nullopt;
  int num_free = n <= 2 ? n : std::min(options_.local_ba_free_keyframes, n - 2);
  num_free = std::max(num_free, 1);
  const int num_fixed = n <= 2 ? 0 : std::min(options_.local_ba_fixed_keyframes, n - num_free);
  int num_fixed_total = num_fixed;

  BundleJob job;
  std::unordered_map<KeyframeId, int> pose_index;
  auto it = map.keyframes.end();
  std::vector<const Keyframe*> window;
  for (int k = 0; k < num_free + num_fixed; ++k) window.push_back(&(--it)->second);
  std::reverse(window.begin(), window.end());  // oldest first: the fixed ones
  // The keyframes outside the window that see the most points of the free keyframes join as
  // fixed ones. Without them the window floats whenever its id neighbours do not share its
  // points (after relocalisation into an old part of the map, or into a loaded map, the
  // keyframes before it by id are elsewhere): the bundle adjustment would then move those old
  // points at will and re-fix the gauge, i.e. the scale, on the newest keyframes.
  {
    std::unordered_map<KeyframeId, int> in_window;
    for (const Keyframe* kf : window) in_window.emplace(kf->id, 1);
    std::unordered_map<KeyframeId, int> shared;
    for (int k = num_fixed; k < static_cast<int>(window.size()); ++k) {
      for (const KeyframeObservation& obs : window[k]->observations) {
        const MapPoint* point = map.FindPoint(obs.point_id);
        if (point == nullptr || !point->good()) continue;
        for (const MapPointObservation& o : point->observations) {
          if (!in_window.count(o.keyframe_id)) ++shared[o.keyframe_id];
        }
      }
    }
    std::vector<std::pair<int, KeyframeId>> ranked;
    for (const auto& [id, count] : shared) ranked.emplace_back(count, id);
    // Most shared first, the newer one on a tie (deterministic order).
    std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second > b.second;
    });
    if (static_cast<int>(ranked.size()) > options_.local_ba_covisible_fixed_keyframes) {
      ranked.resize(options_.local_ba_covisible_fixed_keyframes);
    }
    std::vector<const Keyframe*> covisible;
    for (const auto& [count, id] : ranked) {
      const Keyframe* kf = map.FindKeyframe(id);
      if (kf != nullptr && count >= options_.local_ba_min_shared_points) covisible.push_back(kf);
    }
    window.insert(window.begin(), covisible.begin(), covisible.end());
    num_fixed_total = num_fixed + static_cast<int>(covisible.size());
  }
  for (int k = 0; k < static_cast<int>(window.size()); ++k) {
    pose_index[window[k]->id] = k;
    job.keyframe_ids.push_back(window[k]->id);
    job.problem.T_cam_world.push_back(window[k]->T_map_cam.inverse());
    job.problem.pose_fixed.push_back(k < num_fixed_total ? 1 : 0);
  }

  std::unordered_map<MapPointId, int> point_index;
  for (int k = num_fixed_total; k < static_cast<int>(window.size()); ++k) {
    for (const KeyframeObservation& obs : window[k]->observations) {
      if (obs.point_id == kInvalidMapPointId || point_index.count(obs.point_id)) continue;
      const MapPoint* point = map.FindPoint(obs.point_id);
      if (point == nullptr || !point->good()) continue;
      int in_window = 0;
      for (const MapPointObservation& o : point->observations) {
        in_window += pose_index.count(o.keyframe_id) ? 1 : 0;
      }
      if (in_window < 2) continue;
      const int pi = static_cast<int>(job.point_ids.size());
      point_index[obs.point_id] = pi;
      job.point_ids.push_back(obs.point_id);
      job.problem.points_world.push_back(point->point_map);
      for (const MapPointObservation& o : point->observations) {
        const auto pose_it = pose_index.find(o.keyframe_id);
        if (pose_it == pose_index.end()) continue;
        const Keyframe* okf = window[pose_it->second];
        BundleObservation bo;
        bo.pose_index = pose_it->second;
        bo.point_index = pi;
        bo.x_normalized = okf->observations[o.index].xn;
        job.problem.observations.push_back(bo);
        job.observation_refs.push_back(o);
      }
    }
  }
  if (job.point_ids.empty()) return std::nullopt;
  return job;
}

void LocalMapper::SolveBundle(BundleJob* job) const {
  BundleOptions ba;
  ba.focal_px = focal_px_;
  ba.huber_px = options_.ba_huber_px;
  ba.max_iterations = options_.local_ba_iterations;
  ba.num_threads = 1;
  ba.fix_gauge_if_free = true;
  job->report = AdjustBundle(&job->problem, ba);
}

int LocalMapper::ApplyBundle(const BundleJob& job, Map* map) const {
  if (!job.report.success) return 0;
  for (size_t k = 0; k < job.keyframe_ids.size(); ++k) {
    if (job.problem.pose_fixed[k]) continue;
    Keyframe* kf = map->FindKeyframe(job.keyframe_ids[k]);
    if (kf != nullptr) kf->T_map_cam = job.problem.T_cam_world[k].inverse();
  }
  for (size_t p = 0; p < job.point_ids.size(); ++p) {
    MapPoint* point = map->FindPoint(job.point_ids[p]);
    if (point != nullptr && point->good()) point->point_map = job.problem.points_world[p];
  }
  int cut = 0;
  for (size_t o = 0; o < job.observation_refs.size(); ++o) {
    if (o >= job.report.errors_px.size()) break;
    if (job.report.errors_px[o] <= options_.triangulation_max_error_px) continue;
    const MapPointObservation& ref = job.observation_refs[o];
    const Keyframe* kf = map->FindKeyframe(ref.keyframe_id);
    if (kf == nullptr) continue;
    if (kf->observations[ref.index].point_id !=
        job.point_ids[job.problem.observations[o].point_index]) {
      continue;
    }
    map->RemoveObservation(ref.keyframe_id, ref.index);
    ++cut;
  }
  return cut;
}

int LocalMapper::CullKeyframes(Map* map) const {
  const int n = static_cast<int>(map->keyframes.size());
  if (n < 6) return 0;
  // Candidates: the local window without the newest two; never the first two (map origin
  // and scale).
  std::vector<KeyframeId> candidates;
  auto it = map->keyframes.end();
  std::advance(it, -2);
  for (int k = 0; k < options_.local_ba_free_keyframes && it != map->keyframes.begin(); ++k) {
    --it;
    if (std::distance(map->keyframes.begin(), it) < 2) break;
    candidates.push_back(it->first);
  }
  int culled = 0;
  for (KeyframeId id : candidates) {
    const Keyframe* kf = map->FindKeyframe(id);
    if (kf == nullptr) continue;
    int num_points = 0, num_redundant = 0;
    for (const KeyframeObservation& obs : kf->observations) {
      const MapPoint* point = map->FindPoint(obs.point_id);
      if (point == nullptr || !point->good()) continue;
      ++num_points;
      num_redundant += point->observations.size() >= 4 ? 1 : 0;  // three others
    }
    if (num_points > 0 && num_redundant >= options_.redundant_keyframe_ratio * num_points) {
      map->RemoveKeyframe(id);
      ++culled;
    }
  }
  return culled;
}

}  // namespace mavis::slam::internal
