#include "mavis/slam/internal/relocalizer.h"

#include <algorithm>
#include <numeric>

#include <fmt/format.h>

#include "mavis/geometry/pnp.h"
#include "mavis/slam/internal/image_descriptors.h"

namespace mavis::slam::internal {

Relocalizer::Relocalizer(const SlamOptions& options, const CameraModel* camera, double focal_px)
    : options_(options), camera_(camera), focal_px_(focal_px) {}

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
  std::vector<Eigen::Vector2d> query_xn(query.uv_px.size());
  std::vector<char> query_ok(query.uv_px.size(), 0);
  for (size_t i = 0; i < query.uv_px.size(); ++i) {
    Eigen::Vector3d ray;
    if (camera_->Unproject(query.uv_px[i], &ray)) {
      query_xn[i] = ray.head<2>();
      query_ok[i] = 1;
    }
  }
  std::vector<std::string> attempts;
  for (const RelocCandidate& c : candidates) {
    const auto matches =
        MatchDescriptors(query.descriptors, c.descriptors, options_.reloc_match_ratio);
    std::vector<Eigen::Vector2d> xn;
    std::vector<Eigen::Vector3d> pts;
    std::vector<int> match_index;
    for (int m = 0; m < static_cast<int>(matches.size()); ++m) {
      if (!query_ok[matches[m].first]) continue;
      xn.push_back(query_xn[matches[m].first]);
      pts.push_back(c.points_map[matches[m].second]);
      match_index.push_back(m);
    }
    if (static_cast<int>(xn.size()) < options_.reloc_min_matches) {
      attempts.push_back(fmt::format("keyframe {}: {} matches", c.keyframe_id, xn.size()));
      continue;
    }
    PnpOptions pnp;
    pnp.focal_px = focal_px_;
    pnp.max_error_px = options_.reloc_pnp_error_px;
    pnp.min_inliers = options_.reloc_min_matches;
    pnp.ransac.max_iterations = options_.reloc_pnp_iterations;
    pnp.ransac.seed = options_.seed + 7919 * static_cast<std::uint64_t>(attempt);
    const PnpResult p = EstimatePnp(xn, pts, pnp);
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
