// FeatureTracker: persistent ids and ages, positions that follow the image motion, re-detection
// in emptied cells, thinning of crowded tracks, determinism.

#include <map>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/features/feature_tracker.h"
#include "test_images.h"

namespace mavis::features {
namespace {

using ::testing::HasSubstr;
using testing::RandomTexture;
using ::testing::ThrowsMessage;

// Frames of a texture drifting by `step` pixels per frame.
std::vector<cv::Mat> DriftingFrames(int n, const Eigen::Vector2d& step, std::uint64_t seed) {
  std::vector<cv::Mat> frames;
  for (int k = 0; k < n; ++k) {
    frames.push_back(testing::WaveTexture(240, 180, seed, step.x() * k, step.y() * k));
  }
  return frames;
}

TEST(FeatureTracker, IdsPersistAndPositionsFollowTheMotion) {
  const Eigen::Vector2d step(1.25, -0.75);
  const std::vector<cv::Mat> frames = DriftingFrames(12, step, /*seed=*/31);
  FeatureTracker tracker;
  std::map<TrackId, FeatureTrack> previous;
  std::set<TrackId> ever;
  TrackId max_id = kInvalidTrackId;
  std::vector<double> errors;  // of every tracked step, px
  for (size_t k = 0; k < frames.size(); ++k) {
    const std::vector<FeatureTrack>& tracks = tracker.Process(frames[k]);
    ASSERT_GE(tracks.size(), 60u) << "frame " << k;
    std::map<TrackId, FeatureTrack> current;
    for (const FeatureTrack& t : tracks) {
      ASSERT_TRUE(current.emplace(t.id, t).second) << "duplicate id " << t.id;
      if (t.age == 0) {
        EXPECT_GT(t.id, max_id) << "new tracks get fresh ids";
        EXPECT_EQ(ever.count(t.id), 0u);
        EXPECT_EQ(t.uv_prev_px, t.uv_px);
      } else {
        ASSERT_EQ(previous.count(t.id), 1u) << "a tracked id existed before";
        const FeatureTrack& before = previous.at(t.id);
        EXPECT_EQ(t.age, before.age + 1);
        EXPECT_EQ(t.uv_prev_px, before.uv_px);
        errors.push_back((t.uv_px - t.uv_prev_px - step).norm());
      }
    }
    for (const FeatureTrack& t : tracks) {
      ever.insert(t.id);
      max_id = std::max(max_id, t.id);
    }
    const FeatureTrackerStats& stats = tracker.last_stats();
    if (k == 0) {
      EXPECT_EQ(stats.num_tracked, 0);
      EXPECT_EQ(stats.num_detected, static_cast<int>(tracks.size()));
    } else {
      // A slow drift keeps nearly every track; only those near the leaving border go.
      EXPECT_GE(stats.num_tracked, 0.85 * previous.size()) << "frame " << k;
    }
    previous = std::move(current);
  }
  EXPECT_EQ(tracker.num_frames(), 12);
  // Steps follow the motion: typically to a few hundredths of a pixel, a few near the image
  // border (window partly outside) worse, none beyond the forward-backward bound.
  ASSERT_GT(errors.size(), 500u);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.02);
  EXPECT_LT(errors[errors.size() * 95 / 100], 0.1);
  EXPECT_LT(errors.back(), 0.5);
  // Some tracks lived through the whole sequence.
  int full_age = 0;
  for (const auto& [id, t] : previous) full_age += t.age == 11;
  EXPECT_GE(full_age, 30);
}

TEST(FeatureTracker, RemovedTracksStayGoneAndTheirCellsRefill) {
  const std::vector<cv::Mat> frames = DriftingFrames(3, Eigen::Vector2d(0.5, 0.5), /*seed=*/32);
  FeatureTracker tracker;
  const std::vector<FeatureTrack> first = tracker.Process(frames[0]);
  std::vector<TrackId> drop;
  for (size_t i = 0; i < first.size(); i += 2) drop.push_back(first[i].id);
  drop.push_back(987654);  // unknown ids are ignored
  EXPECT_EQ(tracker.RemoveTracks(drop), static_cast<int>(drop.size()) - 1);
  EXPECT_EQ(tracker.tracks().size(), first.size() - (drop.size() - 1));
  const std::vector<FeatureTrack>& second = tracker.Process(frames[1]);
  const std::set<TrackId> dropped(drop.begin(), drop.end());
  int fresh = 0;
  for (const FeatureTrack& t : second) {
    EXPECT_EQ(dropped.count(t.id), 0u);
    fresh += t.age == 0;
  }
  EXPECT_GE(fresh, 0.8 * (drop.size() - 1)) << "the emptied cells get new corners";
  EXPECT_GE(second.size(), 0.9 * first.size());
}

TEST(FeatureTracker, ReplenishRefillsRemovedCellsAtOnce) {
  const std::vector<cv::Mat> frames = DriftingFrames(2, Eigen::Vector2d(0.5, 0.5), /*seed=*/36);
  FeatureTracker tracker;
  const std::vector<FeatureTrack> first = tracker.Process(frames[0]);
  TrackId max_id = 0;
  for (const FeatureTrack& t : first) max_id = std::max(max_id, t.id);
  EXPECT_EQ(tracker.Replenish(frames[0]), 0) << "no empty cell yet";
  std::vector<TrackId> drop;
  for (size_t i = 0; i < first.size(); i += 3) drop.push_back(first[i].id);
  tracker.RemoveTracks(drop);
  const int added = tracker.Replenish(frames[0]);
  EXPECT_GE(added, 0.8 * drop.size());
  int fresh = 0;
  for (const FeatureTrack& t : tracker.tracks()) {
    if (t.id > max_id) {
      ++fresh;
      EXPECT_EQ(t.age, 0);
    }
  }
  EXPECT_EQ(fresh, added);
  EXPECT_THAT([&] { tracker.Replenish(cv::Mat(10, 10, CV_8UC1)); },
              ThrowsMessage<std::logic_error>(HasSubstr("image of the last Process call")));
}

TEST(FeatureTracker, ThinsCrowdedTracksKeepingTheOldest) {
  // With a thinning distance far above the detector's spacing, the second frame keeps a
  // greedy, oldest-then-lowest-id-first subset of the tracks that are that far apart.
  const std::vector<cv::Mat> frames = DriftingFrames(2, Eigen::Vector2d(0.5, 0.0), /*seed=*/33);
  FeatureTrackerOptions options;
  options.min_track_distance_px = 50.0;
  FeatureTracker tracker(options);
  const std::vector<FeatureTrack> first = tracker.Process(frames[0]);
  ASSERT_GE(first.size(), 40u);
  const std::vector<FeatureTrack>& second = tracker.Process(frames[1]);
  std::vector<FeatureTrack> survivors;
  for (const FeatureTrack& t : second) {
    if (t.age == 1) survivors.push_back(t);
  }
  ASSERT_GE(survivors.size(), 4u);
  EXPECT_LT(survivors.size(), 30u);
  for (size_t i = 0; i < survivors.size(); ++i) {
    for (size_t k = 0; k < i; ++k) {
      EXPECT_GE((survivors[i].uv_px - survivors[k].uv_px).norm(), 50.0);
    }
  }
  // The lowest id of all is never thinned (nothing older to yield to).
  EXPECT_EQ(survivors.front().id, first.front().id);
  const FeatureTrackerStats& stats = tracker.last_stats();
  EXPECT_EQ(stats.num_thinned, stats.num_tracked - static_cast<int>(survivors.size()));
}

TEST(FeatureTracker, IsDeterministic) {
  const std::vector<cv::Mat> frames = DriftingFrames(5, Eigen::Vector2d(2.0, 1.0), /*seed=*/34);
  FeatureTracker a, b;
  for (const cv::Mat& frame : frames) {
    const std::vector<FeatureTrack> ta = a.Process(frame);
    const std::vector<FeatureTrack> tb = b.Process(frame.clone());
    ASSERT_EQ(ta.size(), tb.size());
    for (size_t i = 0; i < ta.size(); ++i) {
      EXPECT_EQ(ta[i].id, tb[i].id);
      EXPECT_EQ(ta[i].uv_px, tb[i].uv_px);
    }
  }
}

TEST(FeatureTracker, ResetForgetsTracksButNotIds) {
  const std::vector<cv::Mat> frames = DriftingFrames(2, Eigen::Vector2d(1.0, 0.0), /*seed=*/35);
  FeatureTracker tracker;
  TrackId max_id = 0;
  for (const FeatureTrack& t : tracker.Process(frames[0])) max_id = std::max(max_id, t.id);
  tracker.Reset();
  EXPECT_TRUE(tracker.tracks().empty());
  for (const FeatureTrack& t : tracker.Process(frames[1])) {
    EXPECT_EQ(t.age, 0);
    EXPECT_GT(t.id, max_id);
  }
}

TEST(FeatureTracker, RejectsASizeChange) {
  FeatureTracker tracker;
  tracker.Process(cv::Mat(120, 160, CV_8UC1, cv::Scalar(3)));
  EXPECT_THAT([&] { tracker.Process(cv::Mat(240, 320, CV_8UC1, cv::Scalar(3))); },
              ThrowsMessage<std::logic_error>(HasSubstr("image size changed")));
  EXPECT_THAT([] { FeatureTracker({.detect_interval = 0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("detect_interval = 0")));
}

}  // namespace
}  // namespace mavis::features
