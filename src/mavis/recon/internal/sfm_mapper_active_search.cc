// SfmMapper's registration by active search: an image no verified pair ties to the model is
// matched by descriptor against the model's 3D points, registered by P3P RANSAC and confirmed by
// a search by projection (docs/recon.md, dinoSparseRing). Split from sfm_mapper.cc, which holds
// the pair-based registration, triangulation and bundle adjustment.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "mavis/base/errors.h"
#include "mavis/geometry/triangulation.h"
#include "mavis/geometry/two_view_geometry.h"
#include "mavis/recon/internal/sfm_mapper.h"

namespace mavis::recon::internal {

double SfmMapper::DescriptorDistance(int image, int feature, int track) const {
  const float* d = problem_.images[image].descriptors.ptr<float>(feature);
  const auto& obs = tracks_.tracks[track];
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < obs.size(); ++e) {
    if (!active_[track][e] || obs[e].image == image) continue;
    const float* o = problem_.images[obs[e].image].descriptors.ptr<float>(obs[e].feature);
    double dot = 0.0;
    for (int k = 0; k < 128; ++k) dot += d[k] * o[k];
    best = std::min(best, std::sqrt(std::max(0.0, 2.0 - 2.0 * dot)));
  }
  return best;
}

SfmMapper::Correspondences SfmMapper::MatchToModel(int image) const {
  // The descriptors of the points' active observations in other images, grouped by point.
  std::vector<int> owner;
  std::vector<const float*> rows;
  for (int t = 0; t < static_cast<int>(tracks_.tracks.size()); ++t) {
    if (!has_point_[t]) continue;
    const auto& obs = tracks_.tracks[t];
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (!active_[t][e] || obs[e].image == image) continue;
      owner.push_back(t);
      rows.push_back(problem_.images[obs[e].image].descriptors.ptr<float>(obs[e].feature));
    }
  }
  Correspondences result;
  if (rows.empty()) return result;
  cv::Mat model(static_cast<int>(rows.size()), 128, CV_32F);
  for (int r = 0; r < model.rows; ++r) std::copy(rows[r], rows[r] + 128, model.ptr<float>(r));
  const cv::Mat& query = problem_.images[image].descriptors;
  cv::Mat similarity;
  cv::gemm(query, model, 1.0, cv::noArray(), 0.0, similarity, cv::GEMM_2_T);
  const auto distance = [](float s) { return std::sqrt(std::max(0.0, 2.0 - 2.0 * s)); };
  // Per feature: the nearest point and the nearest other point (a point's descriptors are
  // contiguous, so its best is the maximum over its run of columns).
  std::map<int, std::pair<double, int>> best_of_track;  // track -> (distance, feature)
  for (int f = 0; f < query.rows; ++f) {
    const float* row = similarity.ptr<float>(f);
    float best = -2.0f, second = -2.0f;
    int best_track = -1;
    for (int c = 0; c < model.rows;) {
      const int t = owner[c];
      float s = row[c];
      for (++c; c < model.rows && owner[c] == t; ++c) s = std::max(s, row[c]);
      if (s > best) {
        second = best;
        best = s;
        best_track = t;
      } else if (s > second) {
        second = s;
      }
    }
    if (best_track < 0) continue;
    const double d1 = distance(best), d2 = distance(second);
    if (d1 > options_.active_search_max_distance) continue;
    if (second > -2.0f && d1 > options_.active_search_max_ratio * d2) continue;
    const auto [it, inserted] = best_of_track.try_emplace(best_track, d1, f);
    if (!inserted && d1 < it->second.first) it->second = {d1, f};
  }
  for (const auto& [t, df] : best_of_track) result.emplace_back(df.second, t);
  return result;
}

SfmMapper::Correspondences SfmMapper::SearchByProjection(
    int image, const SE3d& T_cam_world, const std::vector<char>& skip_tracks) const {
  const SparseCamera& camera = problem_.cameras[problem_.images[image].camera_index];
  const std::vector<Eigen::Vector2d>& uv = problem_.images[image].uv_px;
  // Features bucketed in cells of the search radius: a projection's candidates lie in the 3x3
  // cells around it.
  const double cell = options_.projection_search_px;
  std::map<std::pair<int, int>, std::vector<int>> grid;
  for (int f = 0; f < static_cast<int>(uv.size()); ++f) {
    grid[{static_cast<int>(std::floor(uv[f].x() / cell)),
          static_cast<int>(std::floor(uv[f].y() / cell))}]
        .push_back(f);
  }
  std::map<int, std::pair<double, int>> best_of_feature;  // feature -> (distance, track)
  for (int t = 0; t < static_cast<int>(tracks_.tracks.size()); ++t) {
    if (!has_point_[t] || skip_tracks[t]) continue;
    const Eigen::Vector3d p_cam = T_cam_world * points_[t];
    if (p_cam.z() <= 1e-9) continue;
    const Eigen::Vector2d p = ProjectToPixels(camera, p_cam);
    if (camera.width > 0 && (p.x() < -cell || p.y() < -cell || p.x() > camera.width + cell ||
                             p.y() > camera.height + cell)) {
      continue;
    }
    const int gx = static_cast<int>(std::floor(p.x() / cell));
    const int gy = static_cast<int>(std::floor(p.y() / cell));
    double d1 = std::numeric_limits<double>::infinity(), d2 = d1;
    int best = -1;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const auto it = grid.find({gx + dx, gy + dy});
        if (it == grid.end()) continue;
        for (const int f : it->second) {
          if ((uv[f] - p).norm() > cell) continue;
          const double d = DescriptorDistance(image, f, t);
          if (d < d1) {
            d2 = d1;
            d1 = d;
            best = f;
          } else if (d < d2) {
            d2 = d;
          }
        }
      }
    }
    if (best < 0 || d1 > options_.projection_search_max_distance) continue;
    if (std::isfinite(d2) && d1 > options_.projection_search_max_ratio * d2) continue;
    const auto [it, inserted] = best_of_feature.try_emplace(best, d1, t);
    if (!inserted && d1 < it->second.first) it->second = {d1, t};
  }
  Correspondences result;
  for (const auto& [f, dt] : best_of_feature) result.emplace_back(f, dt.second);
  return result;
}

bool SfmMapper::Attach(int image, int feature, int track) {
  int& own = tracks_.track_of_feature[image][feature];
  auto& obs = tracks_.tracks[track];
  if (own == track) {
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (obs[e].image == image) active_[track][e] = 1;
    }
    return true;
  }
  if (own >= 0) return false;  // the feature belongs to another track
  for (const TrackObservation& o : obs) {
    if (o.image == image) return false;  // one feature per image and track
  }
  obs.push_back({image, feature});
  active_[track].push_back(1);
  own = track;
  return true;
}

PnpResult SfmMapper::RegisterByActiveSearch(int image) {
  PnpResult result;
  if (!has_descriptors_) {
    result.message = "no descriptors for 2D-3D matching";
    return result;
  }
  // The image's tracks with a point first, then descriptor matches for the other points.
  Correspondences candidates;
  std::vector<char> used_track(tracks_.tracks.size(), 0);
  std::vector<char> used_feature(x_[image].size(), 0);
  const std::vector<int>& track_of = tracks_.track_of_feature[image];
  for (int f = 0; f < static_cast<int>(track_of.size()); ++f) {
    const int t = track_of[f];
    if (t < 0 || !has_point_[t]) continue;
    candidates.emplace_back(f, t);
    used_track[t] = used_feature[f] = 1;
  }
  for (const auto& [f, t] : MatchToModel(image)) {
    if (used_track[t] || used_feature[f]) continue;
    candidates.emplace_back(f, t);
    used_track[t] = used_feature[f] = 1;
  }
  const int min_first = std::max(4, options_.active_search_min_inliers);
  if (static_cast<int>(candidates.size()) < min_first) {
    result.message =
        fmt::format("{} 2D-3D matches with the model < {}", candidates.size(), min_first);
    return result;
  }
  PnpOptions po;
  po.focal_px = focal_[image];
  po.max_error_px = options_.pnp_max_error_px;
  po.min_inliers = min_first;
  po.ransac.max_iterations = 10000;
  po.ransac.min_iterations = 200;
  po.ransac.seed = options_.seed + 104729u * static_cast<std::uint64_t>(image + 1);
  const auto solve = [&](const Correspondences& corr) {
    std::vector<Eigen::Vector2d> x;
    std::vector<Eigen::Vector3d> X;
    for (const auto& [f, t] : corr) {
      x.push_back(x_[image][f]);
      X.push_back(points_[t]);
    }
    return EstimatePnp(x, X, po);
  };
  PnpResult first = solve(candidates);
  if (!first.success) {
    result.message =
        fmt::format("2D-3D matching: {} matches, {}", candidates.size(), first.message);
    return result;
  }
  // Search by projection around the pose, twice (the second with the pose refitted on the
  // points the first found), then the final PnP on all of them.
  Correspondences accepted;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (first.inlier_mask[k]) accepted.push_back(candidates[k]);
  }
  SE3d T = first.T_cam_world;
  PnpResult final_pnp = first;
  for (int round = 0; round < 2; ++round) {
    std::vector<char> skip(tracks_.tracks.size(), 0);
    std::vector<char> taken(x_[image].size(), 0);
    for (const auto& [f, t] : accepted) skip[t] = taken[f] = 1;
    Correspondences all = accepted;
    for (const auto& [f, t] : SearchByProjection(image, T, skip)) {
      if (!taken[f]) all.emplace_back(f, t);
    }
    po.min_inliers = options_.min_pnp_inliers;
    PnpResult pnp = solve(all);
    if (!pnp.success || pnp.num_inliers < options_.min_pnp_inliers) {
      result.message = fmt::format(
          "2D-3D matching: {} of {} matches agree, {} with the search by projection < {}",
          first.num_inliers, candidates.size(), pnp.success ? pnp.num_inliers : 0,
          options_.min_pnp_inliers);
      if (round == 0) return result;
      break;
    }
    accepted.clear();
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (pnp.inlier_mask[k]) accepted.push_back(all[k]);
    }
    T = pnp.T_cam_world;
    final_pnp = pnp;
  }
  result = final_pnp;
  result.success = true;
  result.message =
      fmt::format("2D-3D matching: {} of {} matches, {} after the search by projection",
                  first.num_inliers, candidates.size(), result.num_inliers);
  SetPose(image, T, false);
  // Only the descriptor matches join the tracks: the points found by projection alone confirm
  // the pose but, on smooth objects, are often silhouette features of another view's contour,
  // which bias the bundle adjustment (measured: docs/recon.md, "The sparse rings").
  std::vector<char> from_matching(tracks_.tracks.size(), 0);
  for (const auto& [f, t] : candidates) from_matching[t] = 1;
  for (const auto& [f, t] : accepted) {
    if (from_matching[t]) Attach(image, f, t);
  }
  return result;
}

int SfmMapper::ExtendByProjection(int image) {
  if (!has_descriptors_ || !registered_[image]) return 0;
  std::vector<char> skip(tracks_.tracks.size(), 0);
  for (const int t : tracks_.track_of_feature[image]) {
    if (t >= 0) skip[t] = 1;
  }
  int added = 0;
  for (const auto& [f, t] : SearchByProjection(image, T_cam_world_[image], skip)) {
    if (ErrorPx(image, f, points_[t]) >= options_.pnp_max_error_px) continue;
    if (tracks_.track_of_feature[image][f] >= 0) continue;
    if (Attach(image, f, t)) ++added;
  }
  return added;
}

}  // namespace mavis::recon::internal
