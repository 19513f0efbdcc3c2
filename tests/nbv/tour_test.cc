#include "mavis/nbv/tour.h"

#include <algorithm>
#include <numeric>

#include <gtest/gtest.h>

#include "mavis/base/rng.h"
#include "nbv_test_meshes.h"

namespace mavis::nbv {
namespace {

double BruteForceShortest(const Eigen::Vector3d& start,
                          const std::vector<Eigen::Vector3d>& points) {
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  double best = 1e300;
  do {
    best = std::min(best, TourLength(start, points, order));
  } while (std::next_permutation(order.begin(), order.end()));
  return best;
}

// Nearest neighbour + 2-opt + or-opt against the exact shortest open path, on random plane layouts
// of up to 8 views (a heuristic: it may miss the optimum, rarely and by little).
TEST(Tour, NearBruteForceOnSmallInstances) {
  Rng rng(11);
  int optimal = 0;
  double worst_ratio = 1.0;
  const int trials = 60;
  for (int trial = 0; trial < trials; ++trial) {
    const int n = 3 + trial % 6;  // 3..8 views
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < n; ++i)
      points.emplace_back(rng.Uniform(-10, 10), rng.Uniform(-10, 10), 6.0);
    const Eigen::Vector3d start(rng.Uniform(-10, 10), rng.Uniform(-10, 10), 6.0);
    const std::vector<int> order = OrderTour(start, points);
    std::vector<int> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < n; ++i) ASSERT_EQ(sorted[i], i) << "not a permutation";
    const double length = TourLength(start, points, order);
    const double best = BruteForceShortest(start, points);
    ASSERT_GE(length, best - 1e-9);
    worst_ratio = std::max(worst_ratio, length / best);
    if (length <= best + 1e-9) ++optimal;
  }
  // Measured at seed 11: 57 of 60 optimal, the worst 3.1 % longer.
  EXPECT_LE(worst_ratio, 1.05);
  EXPECT_GE(optimal, trials * 9 / 10);
}

TEST(Tour, EmptyAndSingle) {
  EXPECT_TRUE(OrderTour(Eigen::Vector3d::Zero(), {}).empty());
  const std::vector<int> one = OrderTour(Eigen::Vector3d::Zero(), {Eigen::Vector3d(1, 2, 3)});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], 0);
}

// A 4 m tall block between two positions 3 m up: the straight leg would clip it, so the safe
// connection climbs to the cruise altitude, crosses and descends.
TEST(Tour, SafeConnectionClimbsOverTheModel) {
  TriangleMesh mesh = testing::FloorGrid(10, 20.0, 0.0);
  testing::AppendGrid(2, 2.0, Eigen::Vector3d(0, 0, 4), Eigen::Vector3d::UnitX(),
                      Eigen::Vector3d::UnitY(), &mesh);
  const HeightMap height_map(mesh, 0.25, 0.0);
  EXPECT_NEAR(height_map.max_height_m(), 4.0, 1e-12);
  EXPECT_NEAR(height_map.MaxHeightNear(0, 0, 0.0), 4.0, 1e-12);
  EXPECT_NEAR(height_map.MaxHeightNear(5, 5, 1.0), 0.0, 1e-12);
  const SafeTravelOptions options{.clearance_m = 1.0, .radius_m = 0.5, .cruise_z_m = 6.0};
  const Eigen::Vector3d a(-6, 0, 3), b(6, 0, 3);
  const std::vector<Eigen::Vector3d> path = SafeConnection(a, b, height_map, options);
  ASSERT_EQ(path.size(), 3u);
  EXPECT_DOUBLE_EQ(path[0].z(), 6.0);
  EXPECT_DOUBLE_EQ(path[1].z(), 6.0);
  EXPECT_TRUE((path[2] - b).norm() < 1e-12);
  Eigen::Vector3d from = a;
  for (const Eigen::Vector3d& to : path) {
    EXPECT_TRUE(height_map.SegmentClear(from, to, options.radius_m, options.clearance_m));
    from = to;
  }
  EXPECT_NEAR(SafeTravelLength(a, b, height_map, options), 3.0 + 12.0 + 3.0, 1e-9);
  // Beside the block the straight leg is clear.
  const std::vector<Eigen::Vector3d> direct =
      SafeConnection(Eigen::Vector3d(-6, 5, 3), Eigen::Vector3d(6, 5, 3), height_map, options);
  EXPECT_EQ(direct.size(), 1u);
}

}  // namespace
}  // namespace mavis::nbv
