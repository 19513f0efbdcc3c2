// CameraGrouper on known overlap graphs: components, thresholds, stable ids, split and merge.

#include "mavis/coslam/camera_grouping.h"

#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::coslam {
namespace {

using ::testing::ElementsAre;

// n cameras on a line 1 m apart, no overlap; Link() adds symmetric overlap.
struct Graph {
  explicit Graph(int n) : overlap{Eigen::MatrixXi::Zero(n, n), Eigen::MatrixXd::Zero(n, n), {}} {
    for (int i = 0; i < n; ++i) overlap.p_world_cam.emplace_back(i, 0.0, 0.0);
  }
  Graph& Link(int i, int j, int shared, double area) {
    overlap.shared_points(i, j) = overlap.shared_points(j, i) = shared;
    overlap.area_ratio(i, j) = overlap.area_ratio(j, i) = area;
    return *this;
  }
  CameraOverlap overlap;
};

std::vector<std::vector<int>> Members(const CameraGroupingResult& r) {
  std::vector<std::vector<int>> m;
  for (const CameraGroup& g : r.groups) m.push_back(g.cameras);
  return m;
}

TEST(ConnectedComponents, FindsTheComponentsOfAKnownGraph) {
  Eigen::Matrix<bool, -1, -1> a = Eigen::Matrix<bool, -1, -1>::Constant(6, 6, false);
  a(0, 2) = a(2, 0) = true;
  a(2, 4) = a(4, 2) = true;
  a(1, 5) = true;  // one direction is enough
  EXPECT_THAT(ConnectedComponents(a),
              ElementsAre(ElementsAre(0, 2, 4), ElementsAre(1, 5), ElementsAre(3)));
}

TEST(CameraGrouper, LinksNeedSharedPointsAreaAndProximity) {
  CameraGroupingOptions o;
  o.min_shared_points = 5;
  o.min_area_ratio = 0.2;
  CameraGrouper grouper(o);
  Graph g(4);
  g.Link(0, 1, 20, 0.5).Link(1, 2, 5, 0.9).Link(2, 3, 30, 0.1);  // only 0-1 passes
  EXPECT_THAT(Members(grouper.Update(0, g.overlap)),
              ElementsAre(ElementsAre(0, 1), ElementsAre(2), ElementsAre(3)));

  CameraGrouper near(CameraGroupingOptions{});
  Graph far(3);
  far.overlap.p_world_cam[2] = {100.0, 0.0, 0.0};  // initial mean distance ~66 m, so still near
  far.Link(0, 1, 3, 0.1).Link(1, 2, 3, 0.1);
  near.set_initial_mean_distance(1.0);  // now 2 is 99 m > 6 x 1 m from 1
  EXPECT_THAT(Members(near.Update(0, far.overlap)), ElementsAre(ElementsAre(0, 1), ElementsAre(2)));
}

TEST(CameraGrouper, SplitsWhenCamerasStopSharingPointsAndKeepsIds) {
  CameraGrouper grouper;
  Graph together(3);
  together.Link(0, 1, 50, 0.6).Link(1, 2, 40, 0.6);
  const CameraGroupingResult first = grouper.Update(0, together.overlap);
  ASSERT_EQ(first.groups.size(), 1u);
  EXPECT_TRUE(first.events.empty());
  const int id = first.groups[0].id;

  Graph apart(3);
  apart.Link(0, 1, 50, 0.6);  // camera 2 looked away
  const CameraGroupingResult split = grouper.Update(1, apart.overlap);
  EXPECT_THAT(Members(split), ElementsAre(ElementsAre(0, 1), ElementsAre(2)));
  EXPECT_EQ(split.group_of_camera[0], id);  // the larger part keeps the id
  EXPECT_NE(split.group_of_camera[2], id);
  ASSERT_EQ(split.events.size(), 1u);
  EXPECT_EQ(split.events[0].kind, GroupEvent::Kind::kSplit);
  EXPECT_THAT(split.events[0].from_group_ids, ElementsAre(id));
  EXPECT_EQ(split.events[0].to_group_ids.size(), 2u);

  // No change: no events, same ids.
  const CameraGroupingResult same = grouper.Update(2, apart.overlap);
  EXPECT_TRUE(same.events.empty());
  EXPECT_EQ(same.group_of_camera, split.group_of_camera);
}

TEST(CameraGrouper, MergeNeedsStrongerEvidenceThanKeeping) {
  CameraGrouper grouper;
  Graph apart(2);
  grouper.Update(0, apart.overlap);  // two singleton groups
  Graph weak(2);
  weak.Link(0, 1, 5, 0.8);  // would keep a group together, not enough to merge (10 points)
  EXPECT_EQ(grouper.Update(1, weak.overlap).groups.size(), 2u);
  weak.Link(0, 1, 30, 0.3);  // enough points, too little area (0.5)
  EXPECT_EQ(grouper.Update(2, weak.overlap).groups.size(), 2u);
  Graph strong(2);
  strong.Link(0, 1, 10, 0.5);  // exactly the merge thresholds
  const CameraGroupingResult merged = grouper.Update(3, strong.overlap);
  ASSERT_EQ(merged.groups.size(), 1u);
  ASSERT_EQ(merged.events.size(), 1u);
  EXPECT_EQ(merged.events[0].kind, GroupEvent::Kind::kMerge);
  EXPECT_EQ(merged.events[0].from_group_ids.size(), 2u);
  EXPECT_THAT(merged.events[0].to_group_ids, ElementsAre(merged.groups[0].id));
  // Once merged, the weak link keeps them together.
  EXPECT_EQ(grouper.Update(4, weak.overlap).groups.size(), 1u);
}

TEST(CameraGrouper, ARejoinedCameraIsKeptByTheWeakLinkWithoutAMerge) {
  CameraGrouper grouper;
  grouper.Rejoin(0, 1);  // before the first Update: nothing to change
  Graph apart(3);
  apart.Link(0, 1, 50, 0.6);
  grouper.Update(0, apart.overlap);
  const CameraGroupingResult split = grouper.Update(1, Graph(3).Link(0, 1, 50, 0.6).overlap);
  ASSERT_EQ(split.groups.size(), 2u);  // {0, 1} and {2}
  Graph weak(3);
  weak.Link(0, 1, 50, 0.6).Link(1, 2, 3, 0.1);  // far below the merge thresholds
  EXPECT_EQ(grouper.Update(2, weak.overlap).groups.size(), 2u);
  grouper.Rejoin(2, 1);
  EXPECT_THAT(Members(grouper.last()), ElementsAre(ElementsAre(0, 1, 2)));
  const CameraGroupingResult rejoined = grouper.Update(3, weak.overlap);
  EXPECT_THAT(Members(rejoined), ElementsAre(ElementsAre(0, 1, 2)));
  EXPECT_EQ(rejoined.group_of_camera[2], split.group_of_camera[0]);
  EXPECT_TRUE(rejoined.events.empty());
  grouper.Rejoin(2, 0);  // same group: no change
  EXPECT_EQ(grouper.last().groups.size(), 1u);
  EXPECT_THROW(grouper.Rejoin(3, 0), InputError);
}

TEST(CameraGrouper, MergesAreRateLimited) {
  CameraGroupingOptions o;
  o.min_frames_between_merges = 130;
  CameraGrouper grouper(o);
  Graph apart(3), strong01(3), strong012(3);
  strong01.Link(0, 1, 20, 0.7);
  strong012.Link(0, 1, 20, 0.7).Link(1, 2, 20, 0.7);
  grouper.Update(0, apart.overlap);
  ASSERT_EQ(grouper.Update(10, strong01.overlap).events.size(), 1u);  // first merge
  const CameraGroupingResult blocked = grouper.Update(100, strong012.overlap);
  EXPECT_TRUE(blocked.merge_blocked);
  EXPECT_EQ(blocked.groups.size(), 2u);
  const CameraGroupingResult allowed = grouper.Update(140, strong012.overlap);
  EXPECT_FALSE(allowed.merge_blocked);
  EXPECT_EQ(allowed.groups.size(), 1u);
}

TEST(CameraGrouper, SplitAndMergeInOneScenario) {
  // Four robots: {0,1} and {2,3} map apart, then 1 and 2 meet (merge), then 0 looks away (split).
  CameraGrouper grouper;
  Graph pairs(4);
  pairs.Link(0, 1, 40, 0.6).Link(2, 3, 40, 0.6);
  Graph met = pairs;
  met.Link(1, 2, 15, 0.55);
  Graph left = met;
  left.Link(0, 1, 0, 0.0);
  EXPECT_EQ(grouper.Update(0, pairs.overlap).groups.size(), 2u);
  const CameraGroupingResult m = grouper.Update(200, met.overlap);
  ASSERT_EQ(m.groups.size(), 1u);
  ASSERT_EQ(m.events.size(), 1u);
  EXPECT_EQ(m.events[0].kind, GroupEvent::Kind::kMerge);
  const CameraGroupingResult s = grouper.Update(201, left.overlap);
  EXPECT_THAT(Members(s), ElementsAre(ElementsAre(0), ElementsAre(1, 2, 3)));
  ASSERT_EQ(s.events.size(), 1u);
  EXPECT_EQ(s.events[0].kind, GroupEvent::Kind::kSplit);
  EXPECT_EQ(s.group_of_camera[1], m.groups[0].id);
}

TEST(CameraGrouper, BadOverlapIsAnInputError) {
  CameraGrouper grouper;
  Graph g(3);
  grouper.Update(0, g.overlap);
  Graph wrong_size(2);
  EXPECT_THROW(grouper.Update(1, wrong_size.overlap), InputError);
  Graph asym(3);
  asym.overlap.shared_points(0, 1) = 4;
  EXPECT_THROW(grouper.Update(1, asym.overlap), InputError);
  Graph bad_area(3);
  bad_area.Link(0, 2, 5, 1.5);
  EXPECT_THROW(grouper.Update(1, bad_area.overlap), InputError);
  EXPECT_THROW(grouper.set_initial_mean_distance(0.0), InputError);
  CameraGroupingOptions o;
  o.merge_min_area_ratio = -0.1;
  EXPECT_THROW(CameraGrouper{o}, InvalidOptions);
}

}  // namespace
}  // namespace mavis::coslam
