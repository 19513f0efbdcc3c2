// MapPointStateMachine: every transition of the CoSLAM map-point classification.

#include "mavis/coslam/map_point_state.h"

#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::coslam {
namespace {

MapPointEvidence Seen(int cameras = 2, int views = 2) {
  MapPointEvidence e;
  e.num_cameras = cameras;
  e.num_views = views;
  return e;
}

MapPointEvidence StaticFit() {
  MapPointEvidence e = Seen();
  e.static_consistent = true;
  e.dynamic_consistent = true;  // a static point is also consistent at one instant
  return e;
}

MapPointEvidence DynamicFit() {
  MapPointEvidence e = Seen();
  e.dynamic_consistent = true;
  return e;
}

TEST(MapPointState, NewUncertainPointPassingTheStaticTestBecomesLocalStatic) {
  MapPointStateMachine m;
  EXPECT_EQ(m.Update(StaticFit()), TransitionReason::kStaticTest);
  EXPECT_EQ(m.state(), MapPointState::kStatic);
  EXPECT_TRUE(m.is_local_static());
  for (int k = 0; k < 30; ++k) m.Update(StaticFit());
  EXPECT_TRUE(m.is_local_static());
  m.Update(StaticFit());
  EXPECT_FALSE(m.is_local_static());  // static for more than 30 frames
  EXPECT_EQ(m.state(), MapPointState::kStatic);
}

TEST(MapPointState, NewUncertainPointFailingStaticButConsistentNowIsDynamic) {
  MapPointStateMachine m;
  EXPECT_EQ(m.Update(DynamicFit()), TransitionReason::kDynamicConsistent);
  EXPECT_EQ(m.state(), MapPointState::kDynamic);
}

TEST(MapPointState, IllConditionedDynamicPointIsFalse) {
  MapPointStateMachine m;
  MapPointEvidence e = DynamicFit();
  e.well_conditioned = false;  // covariance too large for its depth, or behind a camera
  EXPECT_EQ(m.Update(e), TransitionReason::kInconsistent);
  EXPECT_EQ(m.state(), MapPointState::kFalse);
}

TEST(MapPointState, NewPointFittingNothingIsFalseAndFalseIsFinal) {
  MapPointStateMachine m;
  EXPECT_EQ(m.Update(Seen()), TransitionReason::kInconsistent);
  EXPECT_EQ(m.state(), MapPointState::kFalse);
  EXPECT_EQ(m.Update(StaticFit()), TransitionReason::kNone);
  EXPECT_EQ(m.state(), MapPointState::kFalse);
}

TEST(MapPointState, StaticPoseOutlierBecomesUncertainThenOldRules) {
  MapPointStateMachine m(MapPointState::kStatic);
  EXPECT_EQ(m.Update(StaticFit()), TransitionReason::kNone);
  MapPointEvidence outlier = StaticFit();
  outlier.pose_inlier = false;
  EXPECT_EQ(m.Update(outlier), TransitionReason::kPoseOutlier);
  EXPECT_EQ(m.state(), MapPointState::kUncertain);
  // Old uncertain point: the static test no longer applies; only a consistent triangulation
  // (here with the worst of 3 views removed) saves it.
  MapPointEvidence e = Seen(2, 3);
  e.static_consistent = true;
  e.consistent_without_worst = true;
  EXPECT_EQ(m.Update(e), TransitionReason::kWorstViewRemoved);
  EXPECT_EQ(m.state(), MapPointState::kDynamic);
}

TEST(MapPointState, OldUncertainWithTwoViewsCannotDropAView) {
  MapPointStateMachine m(MapPointState::kUncertain);
  m.Update(DynamicFit());  // new -> dynamic
  MapPointEvidence broken = Seen(2, 2);
  EXPECT_EQ(m.Update(broken), TransitionReason::kInconsistent);  // dynamic -> uncertain
  EXPECT_EQ(m.state(), MapPointState::kUncertain);
  broken.consistent_without_worst = true;  // but only 2 views: removing one leaves nothing
  EXPECT_EQ(m.Update(broken), TransitionReason::kInconsistent);
  EXPECT_EQ(m.state(), MapPointState::kFalse);
}

TEST(MapPointState, DynamicPointThatStopsReturnsToStaticAfterTheWait) {
  MapPointStateOptions o;
  MapPointStateMachine m(MapPointState::kUncertain, o);
  m.Update(DynamicFit());
  ASSERT_EQ(m.state(), MapPointState::kDynamic);
  MapPointEvidence still = StaticFit();
  still.moved_little = true;
  for (int k = 0; k < o.static_after_frames; ++k) {
    EXPECT_EQ(m.Update(still), TransitionReason::kNone) << k;
  }
  EXPECT_EQ(m.state(), MapPointState::kDynamic);
  EXPECT_EQ(m.Update(still), TransitionReason::kStaticTest);  // more than 50 frames
  EXPECT_EQ(m.state(), MapPointState::kStatic);
}

TEST(MapPointState, MovingAgainRestartsTheWait) {
  MapPointStateMachine m;
  m.Update(DynamicFit());
  MapPointEvidence still = StaticFit();
  still.moved_little = true;
  for (int k = 0; k < 40; ++k) m.Update(still);
  m.Update(DynamicFit());  // moved
  EXPECT_EQ(m.little_motion_frames(), 0);
  for (int k = 0; k < 40; ++k) m.Update(still);
  EXPECT_EQ(m.state(), MapPointState::kDynamic);
}

TEST(MapPointState, SingleCameraUncertainOrDynamicIsFalseButStaticIsKept) {
  MapPointStateMachine dynamic;
  dynamic.Update(DynamicFit());
  MapPointEvidence one = DynamicFit();
  one.num_cameras = 1;
  EXPECT_EQ(dynamic.Update(one), TransitionReason::kSingleCamera);
  EXPECT_EQ(dynamic.state(), MapPointState::kFalse);

  MapPointStateMachine uncertain;
  EXPECT_EQ(uncertain.Update(one), TransitionReason::kSingleCamera);
  EXPECT_EQ(uncertain.state(), MapPointState::kFalse);

  MapPointStateMachine still(MapPointState::kStatic);
  one.static_consistent = true;
  EXPECT_EQ(still.Update(one), TransitionReason::kNone);  // one camera tracks static points
  EXPECT_EQ(still.state(), MapPointState::kStatic);
}

TEST(MapPointState, NamesAndInvalidOptions) {
  EXPECT_STREQ(ToString(MapPointState::kUncertain), "uncertain");
  MapPointStateOptions o;
  o.static_after_frames = 0;
  EXPECT_THROW(MapPointStateMachine(MapPointState::kStatic, o), InvalidOptions);
}

}  // namespace
}  // namespace mavis::coslam
