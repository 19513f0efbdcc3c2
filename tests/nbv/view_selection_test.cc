#include "mavis/nbv/view_selection.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "nbv_test_meshes.h"

namespace mavis::nbv {
namespace {

using testing::TestCamera;

SurfacePatch UnseenPatch(const Eigen::Vector3d& p, double area) {
  SurfacePatch patch;
  patch.point_world = p;
  patch.normal_world = Eigen::Vector3d::UnitZ();
  patch.area_m2 = area;
  patch.unseen_area_m2 = area;
  return patch;
}

CameraView CandidateAt(const Eigen::Vector3d& position) {
  return TestCamera(LookAt(position, Eigen::Vector3d(position.x(), position.y(), 0)));
}

std::vector<VisiblePatch> Sees(std::initializer_list<int> patches) {
  std::vector<VisiblePatch> v;
  for (const int p : patches) v.push_back(VisiblePatch{.patch = p, .cos_view_angle = 1.0});
  return v;
}

// Set cover with a unique best pair: candidate 0 sees A B C, 1 sees D E, 2 sees A D, 3 sees F
// (a small patch), 4 sees B E. Covering the most area with two views takes {0, 1} (5 of 5.5 m^2);
// brute force over all pairs confirms it, and greedy must find it.
TEST(ViewSelection, GreedyFindsTheKnownOptimumOfAToyCover) {
  const std::vector<double> areas = {1.0, 1.0, 1.0, 1.0, 1.0, 0.5};
  const std::vector<std::vector<int>> sees = {{0, 1, 2}, {3, 4}, {0, 3}, {5}, {1, 4}};
  std::vector<SurfacePatch> patches;
  for (int p = 0; p < 6; ++p) patches.push_back(UnseenPatch(Eigen::Vector3d(p, 0, 0), areas[p]));
  std::vector<CameraView> candidates;
  std::vector<std::vector<VisiblePatch>> visibility;
  for (std::size_t c = 0; c < sees.size(); ++c) {
    candidates.push_back(CandidateAt(Eigen::Vector3d(c, 3, 5)));
    std::vector<VisiblePatch> v;
    for (const int p : sees[c]) v.push_back(VisiblePatch{.patch = p, .cos_view_angle = 1.0});
    visibility.push_back(v);
  }
  double best_area = 0.0;
  std::pair<int, int> best_pair{-1, -1};
  for (int a = 0; a < 5; ++a) {
    for (int b = a + 1; b < 5; ++b) {
      std::vector<bool> covered(6, false);
      for (const int p : sees[a]) covered[p] = true;
      for (const int p : sees[b]) covered[p] = true;
      double area = 0.0;
      for (int p = 0; p < 6; ++p) area += covered[p] ? areas[p] : 0.0;
      if (area > best_area) {
        best_area = area;
        best_pair = {a, b};
      }
    }
  }
  ASSERT_EQ(best_pair, std::make_pair(0, 1));

  ViewSelectionOptions options;
  options.criterion = SelectionCriterion::kGeometry;
  options.max_views = 2;
  options.min_overlap = 0.0;
  std::vector<SurfacePatch> state = patches;
  const ViewSelectionResult result = SelectViewsGreedy(candidates, visibility, options, &state);
  ASSERT_EQ(result.selected.size(), 2u);
  EXPECT_EQ(result.selected[0].candidate, 0);
  EXPECT_EQ(result.selected[1].candidate, 1);
  EXPECT_NEAR(result.total_gain_m2, best_area, 1e-12);
  EXPECT_EQ(result.stop_reason, "budget");
  // The chosen views joined the patches they see.
  EXPECT_EQ(state[0].view_centers_world.size(), 1u);
  EXPECT_TRUE(state[5].view_centers_world.empty());

  // With budget left, the last patch is taken too, then the gain runs out.
  options.max_views = 10;
  state = patches;
  const ViewSelectionResult all = SelectViewsGreedy(candidates, visibility, options, &state);
  ASSERT_EQ(all.selected.size(), 3u);
  EXPECT_EQ(all.selected[2].candidate, 3);
  EXPECT_EQ(all.stop_reason, "gain below min_gain_m2");
}

TEST(ViewSelection, OverlapConstraintKeepsNewViewsConnected) {
  // Patch 0 has been seen; candidate 0 sees only unseen patches 1-3 (more gain), candidate 1
  // sees patch 0 and patch 1.
  std::vector<SurfacePatch> patches;
  for (int p = 0; p < 4; ++p) patches.push_back(UnseenPatch(Eigen::Vector3d(p, 0, 0), 1.0));
  patches[0].unseen_area_m2 = 0.0;
  patches[0].reconstructed_area_m2 = 1.0;
  patches[0].view_centers_world = {Eigen::Vector3d(0, -2, 5)};
  const std::vector<CameraView> candidates = {CandidateAt({2, 1, 5}), CandidateAt({0.5, 1, 5})};
  const std::vector<std::vector<VisiblePatch>> visibility = {Sees({1, 2, 3}), Sees({0, 1})};
  ViewSelectionOptions options;
  options.criterion = SelectionCriterion::kGeometry;
  options.max_views = 1;
  options.min_overlap = 0.3;
  std::vector<SurfacePatch> state = patches;
  const ViewSelectionResult constrained =
      SelectViewsGreedy(candidates, visibility, options, &state);
  ASSERT_EQ(constrained.selected.size(), 1u);
  EXPECT_EQ(constrained.selected[0].candidate, 1);
  EXPECT_DOUBLE_EQ(constrained.selected[0].overlap, 0.5);
  // Once candidate 1 has seen patch 1, candidate 0 overlaps by a third and qualifies.
  options.max_views = 2;
  state = patches;
  const ViewSelectionResult two = SelectViewsGreedy(candidates, visibility, options, &state);
  ASSERT_EQ(two.selected.size(), 2u);
  EXPECT_EQ(two.selected[1].candidate, 0);
  EXPECT_NEAR(two.selected[1].overlap, 1.0 / 3.0, 1e-12);
  // Without any seen surface nothing qualifies, and the result says why.
  std::vector<SurfacePatch> isolated = {UnseenPatch({0, 0, 0}, 1.0)};
  const ViewSelectionResult none =
      SelectViewsGreedy({CandidateAt({0, 0, 5})}, {Sees({0})}, options, &isolated);
  EXPECT_TRUE(none.selected.empty());
  EXPECT_THAT(none.stop_reason, ::testing::HasSubstr("overlaps"));
}

TEST(ViewSelection, ReconstructabilityPrefersAWideBaseline) {
  // A weak patch seen from straight above: a second view next to the first adds a view but no
  // triangulation angle; one 3 m to the side adds both. The geometry criterion sees no gain in
  // either (the patch is already seen).
  SurfacePatch patch = UnseenPatch({0, 0, 0}, 2.0);
  patch.unseen_area_m2 = 0.0;
  patch.weak_area_m2 = 2.0;
  patch.view_centers_world = {Eigen::Vector3d(0, 0, 5)};
  const std::vector<CameraView> candidates = {CandidateAt({0.05, 0, 5}), CandidateAt({3, 0, 5})};
  const std::vector<std::vector<VisiblePatch>> visibility = {Sees({0}), Sees({0})};
  ViewSelectionOptions options;
  options.max_views = 1;
  options.min_overlap = 0.0;
  std::vector<SurfacePatch> state = {patch};
  const ViewSelectionResult result = SelectViewsGreedy(candidates, visibility, options, &state);
  ASSERT_EQ(result.selected.size(), 1u);
  EXPECT_EQ(result.selected[0].candidate, 1);
  // State: 0.5 * 2/3 + 0.5 * min(1, 31 deg / 10 deg) against 0.5 * 1/3 before.
  EXPECT_NEAR(result.selected[0].gain_m2, 2.0 * (0.5 / 3.0 + 0.5), 1e-9);
  EXPECT_NEAR(PatchState({0, 0, 0}, {{0, 0, 5}, {3, 0, 5}}, 0, options), 0.5 * 2.0 / 3.0 + 0.5,
              1e-12);

  options.criterion = SelectionCriterion::kGeometry;
  state = {patch};
  EXPECT_TRUE(SelectViewsGreedy(candidates, visibility, options, &state).selected.empty());
}

TEST(ViewSelection, ParsesCriterionNames) {
  EXPECT_EQ(ParseSelectionCriterion("geometry"), SelectionCriterion::kGeometry);
  EXPECT_EQ(ParseSelectionCriterion("reconstructability"), SelectionCriterion::kReconstructability);
  EXPECT_THAT([] { ParseSelectionCriterion("best"); },
              ::testing::ThrowsMessage<InvalidOptions>(::testing::HasSubstr("'best'")));
}

}  // namespace
}  // namespace mavis::nbv
