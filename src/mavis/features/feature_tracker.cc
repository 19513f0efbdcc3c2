#include "mavis/features/feature_tracker.h"

#include <algorithm>
#include <unordered_set>
#include <utility>

#include "mavis/base/errors.h"

namespace mavis::features {

void FeatureTrackerOptions::Check() const {
  detector.Check();
  klt.Check();
  MAVIS_CHECK_OPTION_GE(min_track_distance_px, 0.0);
  MAVIS_CHECK_OPTION_GE(detect_interval, 1);
}

FeatureTracker::FeatureTracker(const FeatureTrackerOptions& options)
    : options_((options.Check(), options)), detector_(options.detector), klt_(options.klt) {}

const std::vector<FeatureTrack>& FeatureTracker::Process(const cv::Mat& image,
                                                         const Predictor& predict) {
  MAVIS_CHECK(!image.empty() && image.type() == CV_8UC1,
              "FeatureTracker needs a non-empty 8-bit grey image");
  MAVIS_CHECK(prev_pyramid_.empty() || prev_pyramid_.size() == image.size(),
              "image size changed from {}x{} to {}x{}", prev_pyramid_.size().width,
              prev_pyramid_.size().height, image.cols, image.rows);
  stats_ = {};
  klt_.BuildPyramid(image, &pyramid_);
  const KltPyramid& pyramid = pyramid_;

  if (!prev_pyramid_.empty() && !tracks_.empty()) {
    std::vector<Eigen::Vector2d> prev_uv;
    std::vector<Eigen::Vector2d> predicted;
    prev_uv.reserve(tracks_.size());
    for (const FeatureTrack& track : tracks_) prev_uv.push_back(track.uv_px);
    if (predict) {
      predicted.reserve(prev_uv.size());
      for (const Eigen::Vector2d& uv : prev_uv) predicted.push_back(predict(uv));
    }
    const std::vector<KltPoint> tracked =
        klt_.Track(prev_pyramid_, pyramid, prev_uv, predicted, &stats_.gain);
    std::vector<FeatureTrack> alive;
    alive.reserve(tracks_.size());
    for (size_t i = 0; i < tracks_.size(); ++i) {
      switch (tracked[i].status) {
        case KltStatus::kTracked: {
          FeatureTrack track = tracks_[i];
          track.uv_prev_px = track.uv_px;
          track.uv_px = tracked[i].uv_px;
          track.fb_error_px = tracked[i].fb_error_px;
          ++track.age;
          alive.push_back(track);
          ++stats_.num_tracked;
          break;
        }
        case KltStatus::kNotFound:
          ++stats_.num_not_found;
          break;
        case KltStatus::kOutOfImage:
          ++stats_.num_out_of_image;
          break;
        case KltStatus::kForwardBackward:
          ++stats_.num_fb_rejected;
          break;
      }
    }
    tracks_ = std::move(alive);
    Thin();
  } else {
    tracks_.clear();
  }

  if (num_frames_ % options_.detect_interval == 0) DetectNew(image);
  std::swap(prev_pyramid_, pyramid_);
  ++num_frames_;
  return tracks_;
}

void FeatureTracker::Thin() {
  if (options_.min_track_distance_px <= 0.0 || tracks_.size() < 2) return;
  const double d2 = options_.min_track_distance_px * options_.min_track_distance_px;
  // Older (then lower id) first: a crowded spot keeps its longest-lived track.
  std::vector<size_t> order(tracks_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (tracks_[a].age != tracks_[b].age) return tracks_[a].age > tracks_[b].age;
    return tracks_[a].id < tracks_[b].id;
  });
  std::vector<char> keep(tracks_.size(), 0);
  std::vector<size_t> kept;
  for (size_t i : order) {
    bool crowded = false;
    for (size_t k : kept) {
      if ((tracks_[k].uv_px - tracks_[i].uv_px).squaredNorm() < d2) {
        crowded = true;
        break;
      }
    }
    if (crowded) {
      ++stats_.num_thinned;
    } else {
      keep[i] = 1;
      kept.push_back(i);
    }
  }
  std::vector<FeatureTrack> thinned;
  thinned.reserve(kept.size());
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (keep[i]) thinned.push_back(tracks_[i]);
  }
  tracks_ = std::move(thinned);
}

int FeatureTracker::Replenish(const cv::Mat& image) {
  MAVIS_CHECK(
      !prev_pyramid_.empty() && image.size() == prev_pyramid_.size() && image.type() == CV_8UC1,
      "Replenish needs the 8-bit grey image of the last Process call");
  return DetectNew(image);
}

int FeatureTracker::DetectNew(const cv::Mat& image) {
  std::vector<Eigen::Vector2d> existing;
  existing.reserve(tracks_.size());
  for (const FeatureTrack& track : tracks_) existing.push_back(track.uv_px);
  int detected = 0;
  for (const Corner& corner : detector_.Detect(image, existing)) {
    FeatureTrack track;
    track.id = next_id_++;
    track.uv_px = corner.uv_px;
    track.uv_prev_px = corner.uv_px;
    track.score = corner.score;
    tracks_.push_back(track);
    ++stats_.num_detected;
    ++detected;
  }
  return detected;
}

int FeatureTracker::RemoveTracks(std::span<const TrackId> ids) {
  if (ids.empty()) return 0;
  const std::unordered_set<TrackId> drop(ids.begin(), ids.end());
  const auto end = std::remove_if(tracks_.begin(), tracks_.end(),
                                  [&](const FeatureTrack& t) { return drop.count(t.id) > 0; });
  const int removed = static_cast<int>(tracks_.end() - end);
  tracks_.erase(end, tracks_.end());
  return removed;
}

void FeatureTracker::Reset() {
  tracks_.clear();
  prev_pyramid_ = KltPyramid();
  stats_ = {};
}

}  // namespace mavis::features
