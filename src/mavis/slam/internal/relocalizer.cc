#include "mavis/slam/internal/relocalizer.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "mavis/geometry/pnp.h"
#include "mavis/geometry/pose_optimizer.h"
#include "mavis/slam/internal/image_descriptors.h"

namespace mavis::slam::internal {
namespace {

// The good points of `kf` and of the keyframes that share the most points with it, each with
// the descriptor of its newest view (keyframes are visited newest first).
RefindCandidates LocalMapOf(const Map& map, const Keyframe& kf, int num_covisible) {
  std::unordered_map<KeyframeId, int> shared;
  for (const KeyframeObservation& obs : kf.observations) {
    const MapPoint* point = map.FindPoint(obs.point_id);
    if (point == nullptr || !point->good()) continue;
    for (const MapPointObservation& o : point->observations) {
      if (o.keyframe_id != kf.id) ++shared[o.keyframe_id];
    }
  }
  std::vector<std::pair<int, KeyframeId>> ranked;
  for (const auto& [id, count] : shared) ranked.emplace_back(count, id);
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second > b.second;
  });
  if (static_cast<int>(ranked.size()) > num_covisible) ranked.resize(num_covisible);
  std::vector<const Keyframe*> keyframes = {&kf};
  for (const auto& [count, id] : ranked) {
    if (const Keyframe* other = map.FindKeyframe(id)) keyframes.push_back(other);
  }
  std::sort(keyframes.begin(), keyframes.end(),
            [](const Keyframe* a, const Keyframe* b) { return a->id > b->id; });
  RefindCandidates out;
  std::unordered_set<MapPointId> taken;
  std::vector<std::pair<const Keyframe*, int>> rows;
  for (const Keyframe* k : keyframes) {
    for (int r = 0; r < k->descriptors.rows; ++r) {
      const KeyframeObservation& obs = k->observations[k->descriptor_index[r]];
      if (obs.point_id == kInvalidMapPointId || taken.count(obs.point_id)) continue;
      const MapPoint* point = map.FindPoint(obs.point_id);
      if (point == nullptr || !point->good()) continue;
      taken.insert(point->id);
      out.point_ids.push_back(point->id);
      out.points_map.push_back(point->point_map);
      rows.emplace_back(k, r);
    }
  }
  if (!rows.empty()) {
    out.descriptors.create(static_cast<int>(rows.size()), rows.front().first->descriptors.cols,
                           CV_8U);
    for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
      rows[i].first->descriptors.row(rows[i].second).copyTo(out.descriptors.row(i));
    }
  }
  return out;
}

}  // namespace

Relocalizer::Relocalizer(const SlamOptions& options, const CameraModel* camera, double focal_px)
    : options_(options), camera_(camera), focal_px_(focal_px), refinder_(options, camera) {}

bool Relocalizer::VerifyByProjection(const cv::Mat& image, const RelocCandidate& candidate,
                                     const SE3d& T_cam_map, RelocResult* result) const {
  const std::vector<RefoundPoint> found = refinder_.Match(candidate.local, T_cam_map, image, {});
  if (static_cast<int>(found.size()) < options_.reloc_min_matches) return false;
  std::unordered_map<MapPointId, int> index;
  for (int i = 0; i < static_cast<int>(candidate.local.point_ids.size()); ++i) {
    index.emplace(candidate.local.point_ids[i], i);
  }
  std::vector<PoseObservation> obs;
  std::vector<int> obs_found;
  for (int i = 0; i < static_cast<int>(found.size()); ++i) {
    Eigen::Vector3d ray;
    if (!camera_->Unproject(found[i].corner_uv_px, &ray)) continue;
    PoseObservation o;
    o.x_normalized = ray.head<2>();
    o.point_world = candidate.local.points_map[index.at(found[i].point_id)];
    obs.push_back(o);
    obs_found.push_back(i);
  }
  PoseOptimizerOptions po;
  po.focal_px = focal_px_;
  po.huber_px = 2.0;
  po.outlier_px = options_.reloc_pnp_error_px;
  po.outlier_rounds = 2;
  po.max_iterations = 10;
  po.min_inliers = options_.reloc_min_pnp_inliers;
  const PoseOptimizerResult pose = OptimizePose(T_cam_map, obs, po);
  if (!pose.success || pose.num_inliers < options_.reloc_min_matches) return false;
  result->T_cam_map = pose.T_cam_world;
  result->num_matches = static_cast<int>(obs.size());
  result->num_inliers = pose.num_inliers;
  result->rms_error_px = pose.rms_error_px;
  result->uv_px.clear();
  result->point_ids.clear();
  for (size_t k = 0; k < obs.size(); ++k) {
    if (!pose.inlier_mask[k]) continue;
    result->uv_px.push_back(found[obs_found[k]].corner_uv_px);
    result->point_ids.push_back(found[obs_found[k]].point_id);
  }
  return true;
}

std::vector<RelocCandidate> Relocalizer::SelectCandidates(const Map& map, const cv::Mat& thumbnail,
                                                          std::string* why_none) const {
  std::vector<std::pair<double, const Keyframe*>> ranked;
  double best = 1e9;
  for (const auto& [id, kf] : map.keyframes) {
    const double cost = ThumbnailCost(thumbnail, kf.thumbnail);
    best = std::min(best, cost);
    if (cost < options_.max_thumbnail_cost && !kf.descriptors.empty())
      ranked.emplace_back(cost, &kf);
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  if (static_cast<int>(ranked.size()) > options_.reloc_candidates) {
    ranked.resize(options_.reloc_candidates);
  }
  std::vector<RelocCandidate> out;
  for (const auto& [cost, kf] : ranked) {
    RelocCandidate c;
    c.keyframe_id = kf->id;
    c.thumbnail_cost = cost;
    std::vector<int> rows;
    for (int r = 0; r < kf->descriptors.rows; ++r) {
      const KeyframeObservation& obs = kf->observations[kf->descriptor_index[r]];
      const MapPoint* point = map.FindPoint(obs.point_id);
      if (point == nullptr || !point->good()) continue;
      rows.push_back(r);
      c.point_ids.push_back(point->id);
      c.points_map.push_back(point->point_map);
    }
    if (static_cast<int>(rows.size()) < options_.reloc_min_matches) continue;
    if (options_.reloc_min_pnp_inliers < options_.reloc_min_matches) {
      c.local = LocalMapOf(map, *kf, options_.reloc_local_keyframes);
    }
    c.descriptors.create(static_cast<int>(rows.size()), kf->descriptors.cols, CV_8U);
    for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
      kf->descriptors.row(rows[i]).copyTo(c.descriptors.row(i));
    }
    out.push_back(std::move(c));
  }
  if (out.empty() && why_none != nullptr) {
    *why_none = map.keyframes.empty()
                    ? std::string("the map has no keyframes")
                    : fmt::format(
                          "no keyframe looks like the image (best thumbnail cost {:.1f}, "
                          "need < {}), or none has {} mapped points",
                          best, options_.max_thumbnail_cost, options_.reloc_min_matches);
  }
  return out;
}

RelocResult Relocalizer::Relocalise(const cv::Mat& image,
                                    const std::vector<RelocCandidate>& candidates,
                                    int attempt) const {
  RelocResult result;
  const QueryFeatures query =
      DetectAndDescribe(image, options_.reloc_max_features, options_.reloc_fast_threshold);
  if (query.descriptors.rows < options_.reloc_min_matches) {
    result.reason = fmt::format("only {} ORB corners in the image, need {} (dark or blank image?)",
                                query.descriptors.rows, options_.reloc_min_matches);
    return result;
  }
  result.image_usable = true;
  if (candidates.empty()) {
    result.reason = "no candidate keyframe";
    return result;
  }
  std::vector<Eigen::Vector2d> query_xn(query.uv_px.size());
  std::vector<char> query_ok(query.uv_px.size(), 0);
  for (size_t i = 0; i < query.uv_px.size(); ++i) {
    Eigen::Vector3d ray;
    if (camera_->Unproject(query.uv_px[i], &ray)) {
      query_xn[i] = ray.head<2>();
      query_ok[i] = 1;
    }
  }
  // The candidates with the most descriptor matches first: the thumbnail ranks views by their
  // look as a whole, which a turn of 15-20 deg or an offset of a few decimetres changes more
  // than it changes the corners that the two views share.
  std::vector<std::vector<std::pair<int, int>>> all_matches;
  std::vector<int> order(candidates.size());
  for (const RelocCandidate& c : candidates) {
    all_matches.push_back(
        MatchDescriptors(query.descriptors, c.descriptors, options_.reloc_match_ratio));
  }
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return all_matches[a].size() > all_matches[b].size(); });
  std::vector<std::string> attempts;
  for (const int ci : order) {
    const RelocCandidate& c = candidates[ci];
    const auto& matches = all_matches[ci];
    std::vector<Eigen::Vector2d> xn;
    std::vector<Eigen::Vector3d> pts;
    std::vector<int> match_index;
    for (int m = 0; m < static_cast<int>(matches.size()); ++m) {
      if (!query_ok[matches[m].first]) continue;
      xn.push_back(query_xn[matches[m].first]);
      pts.push_back(c.points_map[matches[m].second]);
      match_index.push_back(m);
    }
    if (static_cast<int>(xn.size()) < options_.reloc_min_pnp_inliers) {
      attempts.push_back(fmt::format("keyframe {}: {} matches", c.keyframe_id, xn.size()));
      continue;
    }
    PnpOptions pnp;
    pnp.focal_px = focal_px_;
    pnp.max_error_px = options_.reloc_pnp_error_px;
    pnp.min_inliers = options_.reloc_min_pnp_inliers;
    pnp.ransac.max_iterations = options_.reloc_pnp_iterations;
    pnp.ransac.seed = options_.seed + 7919 * static_cast<std::uint64_t>(attempt);
    const PnpResult p = EstimatePnp(xn, pts, pnp);
    if (p.success && p.num_inliers >= options_.reloc_min_pnp_inliers &&
        p.num_inliers < options_.reloc_min_matches) {
      // Too few descriptor matches agree to accept, enough to search the local map with.
      if (VerifyByProjection(image, c, p.T_cam_world, &result)) {
        result.success = true;
        result.keyframe_id = c.keyframe_id;
        result.num_pnp_inliers = p.num_inliers;
        return result;
      }
      attempts.push_back(
          fmt::format("keyframe {}: {} matches, {} PnP inliers, not confirmed by its local map",
                      c.keyframe_id, xn.size(), p.num_inliers));
      continue;
    }
    if (!p.success || p.num_inliers < options_.reloc_min_matches) {
      attempts.push_back(fmt::format("keyframe {}: {} matches, {} PnP inliers", c.keyframe_id,
                                     xn.size(), p.num_inliers));
      continue;
    }
    result.success = true;
    result.keyframe_id = c.keyframe_id;
    result.T_cam_map = p.T_cam_world;
    result.num_matches = static_cast<int>(xn.size());
    result.num_inliers = p.num_inliers;
    result.num_pnp_inliers = p.num_inliers;
    result.rms_error_px = p.rms_error_px;
    for (size_t i = 0; i < xn.size(); ++i) {
      if (!p.inlier_mask[i]) continue;
      const auto& m = matches[match_index[i]];
      result.uv_px.push_back(query.uv_px[m.first]);
      result.point_ids.push_back(c.point_ids[m.second]);
    }
    return result;
  }
  std::string joined;
  for (const std::string& a : attempts) joined += (joined.empty() ? "" : "; ") + a;
  result.reason = fmt::format("relocalisation failed ({}; need {} PnP inliers)", joined,
                              options_.reloc_min_matches);
  return result;
}

}  // namespace mavis::slam::internal
