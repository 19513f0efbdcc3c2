#include "mavis/eval/association.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::eval {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Poses at the given stamps (ms); the pose itself does not matter for association.
Trajectory AtMilliseconds(const std::vector<std::int64_t>& stamps_ms) {
  Trajectory trajectory;
  for (const std::int64_t t_ms : stamps_ms) trajectory.push_back({FromMilliseconds(t_ms), SE3d()});
  return trajectory;
}

Trajectory Regular(std::int64_t start_ms, std::int64_t step_ms, int count) {
  std::vector<std::int64_t> stamps;
  for (int i = 0; i < count; ++i) stamps.push_back(start_ms + i * step_ms);
  return AtMilliseconds(stamps);
}

TEST(AssociateTrajectories, EachEstimatePoseTakesTheClosestReferenceStamp) {
  const Trajectory reference = Regular(1000, 10, 100);                   // 100 Hz
  const Trajectory estimate = AtMilliseconds({1003, 1036, 1068, 1101});  // 30 Hz, jittered
  const Association a = AssociateTrajectories(reference, estimate, {});
  EXPECT_FALSE(a.reference_drives);
  EXPECT_THAT(a.estimate_indices, ElementsAre(0, 1, 2, 3));
  EXPECT_THAT(a.reference_indices, ElementsAre(0, 4, 7, 10));
  EXPECT_EQ(a.num_shared_partners, 0u);
}

TEST(AssociateTrajectories, DropsPairsBeyondMaxDiff) {
  // 6 ms after reference k is 4 ms before k + 1: kept with max_diff 5 ms, dropped with 3 ms.
  const Trajectory reference = Regular(0, 10, 50);
  const Trajectory estimate = AtMilliseconds({6, 106, 200});
  Association a = AssociateTrajectories(reference, estimate, {.max_diff_s = 0.005});
  EXPECT_THAT(a.reference_indices, ElementsAre(1, 11, 20));
  a = AssociateTrajectories(reference, estimate, {.max_diff_s = 0.003});
  EXPECT_THAT(a.estimate_indices, ElementsAre(2));
  EXPECT_THAT(a.reference_indices, ElementsAre(20));
}

TEST(AssociateTrajectories, MaxDiffIsInclusive) {
  const Association a =
      AssociateTrajectories(Regular(0, 100, 5), AtMilliseconds({10, 211}), {.max_diff_s = 0.010});
  EXPECT_THAT(a.estimate_indices, ElementsAre(0));
}

TEST(AssociateTrajectories, OffsetIsAddedToTheEstimateStamps) {
  const Trajectory reference = Regular(0, 10, 100);
  const Trajectory estimate = Regular(500, 50, 6);  // 20 Hz, from 0.5 s
  Association a = AssociateTrajectories(reference, estimate, {.max_diff_s = 0.001});
  EXPECT_THAT(a.reference_indices, ElementsAre(50, 55, 60, 65, 70, 75));
  a = AssociateTrajectories(reference, estimate, {.max_diff_s = 0.001, .offset_s = -0.3});
  EXPECT_THAT(a.reference_indices, ElementsAre(20, 25, 30, 35, 40, 45));
}

TEST(AssociateTrajectories, OffsetAppliesTheSameWayWhenTheReferenceDrives) {
  const Trajectory reference = Regular(200, 50, 4);
  const Trajectory estimate = Regular(0, 10, 100);
  const Association a =
      AssociateTrajectories(reference, estimate, {.max_diff_s = 0.001, .offset_s = 0.1});
  EXPECT_TRUE(a.reference_drives);
  EXPECT_THAT(a.reference_indices, ElementsAre(0, 1, 2, 3));
  // t_est + 0.1 s = t_ref: est stamps 100, 150, 200, 250 ms.
  EXPECT_THAT(a.estimate_indices, ElementsAre(10, 15, 20, 25));
}

TEST(AssociateTrajectories, EqualCountsLetTheEstimateDrive) {
  const Association a = AssociateTrajectories(Regular(0, 10, 5), Regular(2, 10, 5), {});
  EXPECT_FALSE(a.reference_drives);
  EXPECT_THAT(a.reference_indices, ElementsAre(0, 1, 2, 3, 4));
}

TEST(AssociateTrajectories, TiesGoToTheEarlierStamp) {
  const Association a =
      AssociateTrajectories(Regular(0, 10, 10), AtMilliseconds({5, 15}), {.max_diff_s = 0.01});
  EXPECT_THAT(a.reference_indices, ElementsAre(0, 1));
}

TEST(AssociateTrajectories, CountsSharedPartnersAsEvoAllowsThem) {
  // Two estimate poses closest to the same reference pose: evo keeps both pairs.
  const Association a =
      AssociateTrajectories(Regular(0, 100, 10), AtMilliseconds({98, 102, 300}), {});
  EXPECT_THAT(a.reference_indices, ElementsAre(1, 1, 3));
  EXPECT_EQ(a.num_shared_partners, 1u);
}

TEST(AssociateTrajectories, EmptyInputGivesNoPairs) {
  EXPECT_EQ(AssociateTrajectories({}, Regular(0, 10, 3), {}).size(), 0u);
  EXPECT_EQ(AssociateTrajectories(Regular(0, 10, 3), {}, {}).size(), 0u);
}

TEST(AssociateTrajectories, RejectsBadOptions) {
  EXPECT_THAT([] { AssociateTrajectories({}, {}, {.max_diff_s = -1.0}); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("max_diff_s")));
}

TEST(AssociateTrajectories, UnsortedInputIsABug) {
  EXPECT_THROW(AssociateTrajectories(AtMilliseconds({10, 0}), Regular(0, 10, 3), {}),
               std::logic_error);
}

TEST(SelectPoses, KeepsTheGivenOrder) {
  const Trajectory selected = SelectPoses(Regular(0, 10, 5), {3, 1});
  ASSERT_EQ(selected.size(), 2u);
  EXPECT_EQ(selected[0].t_ns, FromMilliseconds(30));
  EXPECT_EQ(selected[1].t_ns, FromMilliseconds(10));
}

}  // namespace
}  // namespace mavis::eval
