#include "mavis/coslam/metric_alignment.h"

#include <vector>

#include <gtest/gtest.h>

#include "mavis/base/rng.h"
#include "test_support.h"

namespace mavis::coslam {
namespace {

TEST(MetricAlignment, RecoversSimilarityFromPoints) {
  Rng rng(11);
  const Sim3d S(2.5, mavis::testing::RandomRotation(rng), Eigen::Vector3d(1, -2, 3));
  std::vector<Eigen::Vector3d> map, world;
  for (int i = 0; i < 4; ++i) {  // four marker centres
    map.push_back(rng.Gaussian3(1.0));
    world.push_back(S * map.back());
  }
  const MetricAlignment a = AlignPointsByScaleAndKabsch(map, world);
  ASSERT_TRUE(a.ok) << a.reason;
  EXPECT_NEAR(a.S_world_map.scale(), 2.5, 1e-9);
  EXPECT_LT(a.rms_m, 1e-9);
}

TEST(MetricAlignment, TwoStartPosesFixScaleAndRotation) {
  Rng rng(12);
  const Sim3d S(0.4, mavis::testing::RandomRotation(rng), Eigen::Vector3d(-1, 0.5, 2));
  const std::vector<SE3d> map = {SE3d(), mavis::testing::RandomPose(rng, 2.0)};
  const std::vector<SE3d> world = {S.TransformPose(map[0]), S.TransformPose(map[1])};
  const MetricAlignment a = AlignStartPoses(map, world);
  ASSERT_TRUE(a.ok) << a.reason;
  EXPECT_NEAR(a.S_world_map.scale(), 0.4, 1e-9);
  EXPECT_LT((a.S_world_map.rotation().inverse() * S.rotation()).Log().norm(), 1e-9);
  EXPECT_LT((a.S_world_map.translation() - S.translation()).norm(), 1e-9);
}

TEST(MetricAlignment, ReportsDegenerateInput) {
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(AlignPointsByScaleAndKabsch(two, two).ok);
  const std::vector<SE3d> same = {SE3d(), SE3d()};
  EXPECT_FALSE(AlignStartPoses(same, same).ok);
}

}  // namespace
}  // namespace mavis::coslam
