#include "mavis/slam/internal/point_refinder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include <opencv2/core.hpp>

#include "mavis/slam/internal/image_descriptors.h"

namespace mavis::slam::internal {
namespace {

// Pixels into square cells, for the radius searches.
class PixelGrid {
 public:
  PixelGrid(int width, int height, double cell_px)
      : cell_px_(cell_px),
        cols_(std::max(1, static_cast<int>(std::ceil(width / cell_px)))),
        rows_(std::max(1, static_cast<int>(std::ceil(height / cell_px)))),
        cells_(static_cast<std::size_t>(cols_) * rows_) {}

  void Add(const Eigen::Vector2d& uv, int index) { cells_[Cell(uv)].push_back(index); }

  // Calls fn(index) for the entries of the cells that a disc of radius r_px at uv touches.
  template <typename Fn>
  void ForNear(const Eigen::Vector2d& uv, double r_px, Fn&& fn) const {
    const int x0 = std::clamp(static_cast<int>((uv.x() - r_px) / cell_px_), 0, cols_ - 1);
    const int x1 = std::clamp(static_cast<int>((uv.x() + r_px) / cell_px_), 0, cols_ - 1);
    const int y0 = std::clamp(static_cast<int>((uv.y() - r_px) / cell_px_), 0, rows_ - 1);
    const int y1 = std::clamp(static_cast<int>((uv.y() + r_px) / cell_px_), 0, rows_ - 1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        for (int index : cells_[static_cast<std::size_t>(y) * cols_ + x]) fn(index);
      }
    }
  }

 private:
  std::size_t Cell(const Eigen::Vector2d& uv) const {
    const int x = std::clamp(static_cast<int>(uv.x() / cell_px_), 0, cols_ - 1);
    const int y = std::clamp(static_cast<int>(uv.y() / cell_px_), 0, rows_ - 1);
    return static_cast<std::size_t>(y) * cols_ + x;
  }

  double cell_px_;
  int cols_, rows_;
  std::vector<std::vector<int>> cells_;
};

int Hamming(const cv::Mat& a, int ra, const cv::Mat& b, int rb) {
  return static_cast<int>(cv::norm(a.row(ra), b.row(rb), cv::NORM_HAMMING));
}

}  // namespace

PointRefinder::PointRefinder(const SlamOptions& options, const CameraModel* camera)
    : options_(options), camera_(camera) {}

RefindCandidates PointRefinder::Collect(const Map& map,
                                        const std::unordered_set<MapPointId>& tracked) const {
  RefindCandidates out;
  std::unordered_set<MapPointId> taken;
  std::vector<std::pair<const Keyframe*, int>> rows;  // the descriptor row of each candidate
  int k = 0;
  for (auto it = map.keyframes.rbegin();
       it != map.keyframes.rend() && k < options_.refind_keyframes; ++it, ++k) {
    const Keyframe& kf = it->second;
    for (int r = 0; r < kf.descriptors.rows; ++r) {
      const KeyframeObservation& obs = kf.observations[kf.descriptor_index[r]];
      if (obs.point_id == kInvalidMapPointId || tracked.count(obs.point_id) ||
          taken.count(obs.point_id)) {
        continue;
      }
      const MapPoint* point = map.FindPoint(obs.point_id);
      if (point == nullptr || !point->good()) continue;
      taken.insert(point->id);  // newest keyframe view first: the most similar appearance
      out.point_ids.push_back(point->id);
      out.points_map.push_back(point->point_map);
      rows.emplace_back(&kf, r);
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

std::vector<RefoundPoint> PointRefinder::Match(const RefindCandidates& candidates,
                                               const SE3d& T_cam_map, const cv::Mat& image,
                                               const std::vector<Eigen::Vector2d>& occupied_uv,
                                               double radius_px) const {
  std::vector<RefoundPoint> out;
  if (candidates.point_ids.empty()) return out;
  const double margin_px = options_.tracker.detector.border_px;
  std::vector<int> in_view;
  std::vector<Eigen::Vector2d> projected;
  for (int i = 0; i < static_cast<int>(candidates.point_ids.size()); ++i) {
    const Eigen::Vector3d p_cam = T_cam_map * candidates.points_map[i];
    Eigen::Vector2d uv;
    if (p_cam.z() <= 0.0 || !camera_->Project(p_cam, &uv) || !camera_->InImage(uv, margin_px)) {
      continue;
    }
    in_view.push_back(i);
    projected.push_back(uv);
  }
  if (in_view.empty()) return out;

  const QueryFeatures query =
      DetectAndDescribe(image, options_.reloc_max_features, options_.reloc_fast_threshold);
  if (query.descriptors.empty()) return out;
  const double radius = radius_px > 0.0 ? radius_px : options_.refind_radius_px;
  PixelGrid corners(image.cols, image.rows, std::max(8.0, radius));
  for (int q = 0; q < static_cast<int>(query.uv_px.size()); ++q) corners.Add(query.uv_px[q], q);
  const double min_d = options_.tracker.min_track_distance_px;
  PixelGrid occupied(image.cols, image.rows, std::max(8.0, min_d));
  for (int t = 0; t < static_cast<int>(occupied_uv.size()); ++t) occupied.Add(occupied_uv[t], t);
  auto is_occupied = [&](const Eigen::Vector2d& uv) {
    bool near = false;
    occupied.ForNear(uv, min_d,
                     [&](int t) { near |= (occupied_uv[t] - uv).squaredNorm() < min_d * min_d; });
    return near;
  };

  // Best corner per candidate, then one candidate per corner (the closer descriptor).
  std::unordered_map<int, RefoundPoint> by_corner;
  for (std::size_t k = 0; k < in_view.size(); ++k) {
    const int i = in_view[k];
    int best = std::numeric_limits<int>::max(), second = best, best_q = -1;
    corners.ForNear(projected[k], radius, [&](int q) {
      if ((query.uv_px[q] - projected[k]).squaredNorm() > radius * radius) return;
      const int d = Hamming(candidates.descriptors, i, query.descriptors, q);
      if (d < best) {
        second = best;
        best = d;
        best_q = q;
      } else if (d < second) {
        second = d;
      }
    });
    if (best_q < 0 || best > options_.refind_max_hamming) continue;
    if (second != std::numeric_limits<int>::max() && best > options_.reloc_match_ratio * second) {
      continue;
    }
    auto [it, inserted] = by_corner.try_emplace(best_q);
    if (inserted || best < it->second.distance) {
      // The track starts where the pose puts the point, not on the corner: a FAST corner can
      // sit a pixel or two from the corner the keyframes tracked, which would bias the point's
      // reprojection from then on; the corner only confirms that the point is there.
      it->second = {candidates.point_ids[i], projected[k], query.uv_px[best_q], best};
    }
  }
  std::vector<std::pair<int, RefoundPoint>> sorted(by_corner.begin(), by_corner.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return a.second.distance != b.second.distance ? a.second.distance < b.second.distance
                                                  : a.first < b.first;
  });
  std::vector<Eigen::Vector2d> placed;
  for (const auto& [q, found] : sorted) {
    if (is_occupied(found.uv_px)) continue;
    bool crowded = false;
    for (const Eigen::Vector2d& p : placed)
      crowded |= (p - found.uv_px).squaredNorm() < min_d * min_d;
    if (crowded) continue;
    placed.push_back(found.uv_px);
    out.push_back(found);
  }
  return out;
}

}  // namespace mavis::slam::internal
