#include "mavis/slam/internal/track_set.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::slam::internal {

TrackSet::TrackSet(const features::FeatureTrackerOptions& options, const CameraModel* camera)
    : options_(options), camera_(camera), detector_(options.detector), klt_(options.klt) {}

bool TrackSet::Undistort(const Eigen::Vector2d& uv, Eigen::Vector2d* xn) const {
  Eigen::Vector3d ray;
  if (!camera_->Unproject(uv, &ray)) return false;
  *xn = ray.head<2>();
  return true;
}

int TrackSet::Advance(const cv::Mat& image, std::span<const Eigen::Vector2d> predicted_uv,
                      const Eigen::Matrix3d* H_cur_prev) {
  MAVIS_CHECK(predicted_uv.empty() || predicted_uv.size() == tracks_.size());
  klt_.BuildPyramid(image, &pyramid_);
  int lost = 0;
  if (!prev_pyramid_.empty() && prev_pyramid_.size() == pyramid_.size() && !tracks_.empty()) {
    std::vector<Eigen::Vector2d> prev_uv;
    prev_uv.reserve(tracks_.size());
    for (const Track& t : tracks_) prev_uv.push_back(t.uv_px);
    const features::KltPyramid* from = &prev_pyramid_;
    if (H_cur_prev != nullptr && !prev_image_.empty()) {
      // warped(H x) = prev(x): a track at x in the previous image is at H x in the warped one,
      // with its window turned as the view turned.
      cv::Mat H, warped;
      cv::eigen2cv(*H_cur_prev, H);
      cv::warpPerspective(prev_image_, warped, H, prev_image_.size(), cv::INTER_LINEAR,
                          cv::BORDER_REPLICATE);
      klt_.BuildPyramid(warped, &warped_pyramid_);
      from = &warped_pyramid_;
      for (Eigen::Vector2d& uv : prev_uv) {
        const Eigen::Vector3d x = *H_cur_prev * uv.homogeneous();
        if (std::abs(x.z()) > 1e-9) uv = x.hnormalized();
      }
    }
    const std::vector<features::KltPoint> result =
        klt_.Track(*from, pyramid_, prev_uv, predicted_uv);
    std::vector<Track> alive;
    alive.reserve(tracks_.size());
    for (size_t i = 0; i < tracks_.size(); ++i) {
      Track t = tracks_[i];
      if (result[i].status != features::KltStatus::kTracked || !Undistort(result[i].uv_px, &t.xn)) {
        ++lost;
        continue;
      }
      t.uv_px = result[i].uv_px;
      ++t.age;
      alive.push_back(t);
    }
    tracks_ = std::move(alive);
    Thin();
  } else {
    lost = static_cast<int>(tracks_.size());
    tracks_.clear();
  }
  std::swap(prev_pyramid_, pyramid_);
  image.copyTo(prev_image_);
  return lost;
}

void TrackSet::Thin() {
  const double d = options_.min_track_distance_px;
  if (d <= 0.0 || tracks_.size() < 2) return;
  // Mapped tracks, then older ones, win a crowded spot.
  std::vector<int> order(tracks_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const bool ma = tracks_[a].point_id != kInvalidMapPointId;
    const bool mb = tracks_[b].point_id != kInvalidMapPointId;
    if (ma != mb) return ma;
    if (tracks_[a].age != tracks_[b].age) return tracks_[a].age > tracks_[b].age;
    return tracks_[a].id < tracks_[b].id;
  });
  std::vector<char> remove(tracks_.size(), 0);
  std::vector<int> kept;
  kept.reserve(tracks_.size());
  for (int i : order) {
    bool crowded = false;
    for (int k : kept) {
      if ((tracks_[k].uv_px - tracks_[i].uv_px).squaredNorm() < d * d) {
        crowded = true;
        break;
      }
    }
    if (crowded) {
      remove[i] = 1;
    } else {
      kept.push_back(i);
    }
  }
  RemoveIf(remove);
}

int TrackSet::Detect(const cv::Mat& image) {
  std::vector<Eigen::Vector2d> existing;
  existing.reserve(tracks_.size());
  for (const Track& t : tracks_) existing.push_back(t.uv_px);
  int added = 0;
  for (const features::Corner& corner : detector_.Detect(image, existing)) {
    Track t;
    if (!Undistort(corner.uv_px, &t.xn)) continue;
    t.id = next_id_++;
    t.uv_px = corner.uv_px;
    tracks_.push_back(t);
    ++added;
  }
  return added;
}

bool TrackSet::Seed(const Eigen::Vector2d& uv_px, MapPointId point_id) {
  if (!camera_->InImage(uv_px, options_.detector.border_px)) return false;
  Track t;
  if (!Undistort(uv_px, &t.xn)) return false;
  t.id = next_id_++;
  t.uv_px = uv_px;
  t.point_id = point_id;
  tracks_.push_back(t);
  return true;
}

void TrackSet::RemoveIf(const std::vector<char>& remove) {
  MAVIS_CHECK(remove.size() == tracks_.size());
  size_t out = 0;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (!remove[i]) tracks_[out++] = tracks_[i];
  }
  tracks_.resize(out);
}

void TrackSet::Clear() { tracks_.clear(); }

}  // namespace mavis::slam::internal
