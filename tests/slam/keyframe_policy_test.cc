#include "mavis/slam/internal/keyframe_policy.h"

#include <gtest/gtest.h>

namespace mavis::slam::internal {
namespace {

KeyframeQuery Moving() {
  KeyframeQuery q;
  q.frames_since_keyframe = 12;
  q.center_map = Eigen::Vector3d(1.0, 0.0, 0.0);
  q.active_centers_map = {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(-1.0, 0.0, 0.0)};
  q.mean_baseline = 1.0;
  q.num_tracks = 300;
  q.num_mapped = 200;
  q.num_old_mapped = 150;  // 50 % of the tracks: below 60 %
  q.num_new_mapped = 50;
  return q;
}

TEST(KeyframePolicy, InsertsWhenOldPointsRunOut) {
  const KeyframeDecision d = DecideKeyframe(Moving(), SlamOptions{});
  EXPECT_TRUE(d.insert) << d.why;
  EXPECT_NE(d.why.find("old points"), std::string::npos) << d.why;
}

TEST(KeyframePolicy, WaitsForTenFrames) {
  KeyframeQuery q = Moving();
  q.frames_since_keyframe = 9;
  const KeyframeDecision d = DecideKeyframe(q, SlamOptions{});
  EXPECT_FALSE(d.insert);
  EXPECT_NE(d.why.find("9 frames"), std::string::npos) << d.why;
}

TEST(KeyframePolicy, NeedsBaselineToEveryActiveKeyframe) {
  KeyframeQuery q = Moving();
  q.active_centers_map.push_back(Eigen::Vector3d(0.7, 0.0, 0.0));  // 0.3 < 0.5 x mean
  const KeyframeDecision d = DecideKeyframe(q, SlamOptions{});
  EXPECT_FALSE(d.insert);
  EXPECT_NE(d.why.find("baseline"), std::string::npos) << d.why;
}

TEST(KeyframePolicy, InsertsWhenManyNewPoints) {
  KeyframeQuery q = Moving();
  q.num_old_mapped = 250;  // 83 % old: rule (a) does not fire
  q.num_mapped = 300;
  q.num_new_mapped = 100;  // 33 % > 30 %
  EXPECT_TRUE(DecideKeyframe(q, SlamOptions{}).insert);
  q.num_new_mapped = 60;  // 20 %
  const KeyframeDecision d = DecideKeyframe(q, SlamOptions{});
  EXPECT_FALSE(d.insert) << d.why;
}

TEST(KeyframePolicy, StarvingMapGetsAnEarlyKeyframe) {
  KeyframeQuery q = Moving();
  q.frames_since_keyframe = 5;
  q.num_mapped = 40;
  q.num_old_mapped = 40;
  q.num_new_mapped = 0;
  EXPECT_TRUE(DecideKeyframe(q, SlamOptions{}).insert);
  q.frames_since_keyframe = 4;
  EXPECT_FALSE(DecideKeyframe(q, SlamOptions{}).insert);
}

TEST(KeyframePolicy, TrackingAboutToFailGetsAKeyframeWhateverTheBaseline) {
  KeyframeQuery q = Moving();
  q.active_centers_map.push_back(Eigen::Vector3d(0.95, 0.0, 0.0));  // almost no baseline
  q.frames_since_keyframe = 2;
  q.num_mapped = 39;
  q.num_old_mapped = 39;
  q.num_new_mapped = 0;
  const KeyframeDecision d = DecideKeyframe(q, SlamOptions{});
  EXPECT_TRUE(d.insert);
  EXPECT_NE(d.why.find("about to fail"), std::string::npos) << d.why;
  q.frames_since_keyframe = 1;  // never two keyframes in a row
  EXPECT_FALSE(DecideKeyframe(q, SlamOptions{}).insert);
}

}  // namespace
}  // namespace mavis::slam::internal
