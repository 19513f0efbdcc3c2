#include "mavis/io/tum_trajectory.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "test_support.h"

namespace mavis::io {
namespace {

using ::mavis::testing::PoseNear;
using ::mavis::testing::RandomPose;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::TestTempDir;
using ::mavis::testing::WriteTestFile;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

Trajectory RandomTrajectory(Rng& rng, int n) {
  Trajectory trajectory;
  Timestamp t_ns = 1403715273262142976;
  for (int i = 0; i < n; ++i) {
    t_ns += rng.UniformInt(1, 50'000'000);
    trajectory.push_back({t_ns, RandomPose(rng, 100.0)});
  }
  return trajectory;
}

TEST(TumTrajectory, RoundTripKeepsNanosecondsAndPoses) {
  Rng rng(/*seed=*/11);
  const Trajectory written = RandomTrajectory(rng, 200);
  const auto path = TestTempDir() / "round_trip.txt";
  WriteTumTrajectory(path, written,
                     {.time_decimals = 9, .comment = "timestamp tx ty tz qx qy qz qw"});
  const Trajectory read = ReadTumTrajectory(path);
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].t_ns, written[i].t_ns);
    EXPECT_THAT(read[i].T_world_x, PoseNear(written[i].T_world_x, 1e-9));
    EXPECT_LE((read[i].T_world_x.translation() - written[i].T_world_x.translation()).norm(), 1e-9);
  }
}

TEST(TumTrajectory, WritesExactNanosecondsAndRoundsFewerDecimals) {
  const Trajectory trajectory = {{1403715273262142976, SE3d()}};
  EXPECT_THAT(FormatTumTrajectory(trajectory), StartsWith("1403715273.262142976 0 0 0 0 0 0 1\n"));
  EXPECT_THAT(FormatTumTrajectory(trajectory, {.time_decimals = 6}),
              StartsWith("1403715273.262143 "));
  EXPECT_THAT(FormatTumTrajectory(trajectory, {.time_decimals = 0}), StartsWith("1403715273 "));
  EXPECT_THAT(FormatTumTrajectory({{-1'500'000'000, SE3d()}}, {.time_decimals = 1}),
              StartsWith("-1.5 "));
  EXPECT_THROW(FormatTumTrajectory(trajectory, {.time_decimals = 10}), InvalidOptions);
}

TEST(TumTrajectory, ReadsCommentsAndNormalisesNearUnitQuaternions) {
  const auto path = WriteTestFile("gt.txt",
                                  "# timestamp tx ty tz qx qy qz qw\n"
                                  "\n"
                                  "1305031098.6659 1.3563 0.6305 1.6380 0 0 0 1.0005\r\n"
                                  "1305031098.6758\t1 2 3 0 0 0.7071068 0.7071068\n");
  const Trajectory trajectory = ReadTumTrajectory(path);
  ASSERT_EQ(trajectory.size(), 2u);
  EXPECT_EQ(trajectory[0].t_ns, 1305031098665900000);
  EXPECT_EQ(trajectory[1].t_ns, 1305031098675800000);
  EXPECT_NEAR(trajectory[0].T_world_x.rotation().quaternion().norm(), 1.0, 1e-15);
  EXPECT_NEAR(trajectory[0].T_world_x.translation().x(), 1.3563, 1e-15);
  const Eigen::Vector3d x_rotated = trajectory[1].T_world_x.rotation() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_rotated.y(), 1.0, 1e-7);  // 90 degrees about z
}

TEST(TumTrajectory, RejectsWrongFieldCount) {
  const auto path = WriteTestFile("short.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n");
  EXPECT_THAT([&] { ReadTumTrajectory(path); },
              ThrowsMessage<InputError>(HasSubstr("short.txt:2: expected 8 fields, got 7")));
}

TEST(TumTrajectory, RejectsNanAndJunk) {
  const auto nan = WriteTestFile("nan.txt", "# c\n1 0 nan 0 0 0 0 1\n");
  EXPECT_THAT([&] { ReadTumTrajectory(nan); }, ThrowsMessage<InputError>(HasSubstr("nan.txt:2")));
  const auto junk = WriteTestFile("junk.txt", "1 0 0 0 0 0 0 1x\n");
  EXPECT_THAT([&] { ReadTumTrajectory(junk); }, ThrowsMessage<InputError>(HasSubstr("junk.txt:1")));
  const auto stamp = WriteTestFile("stamp.txt", "1.2.3 0 0 0 0 0 0 1\n");
  EXPECT_THAT([&] { ReadTumTrajectory(stamp); },
              ThrowsMessage<InputError>(HasSubstr("stamp.txt:1")));
}

TEST(TumTrajectory, RejectsStampsThatDoNotIncrease) {
  const auto back =
      WriteTestFile("back.txt", "1 0 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n");
  EXPECT_THAT([&] { ReadTumTrajectory(back); },
              ThrowsMessage<InputError>(HasSubstr("back.txt:3: timestamp 2.000000000 is before")));
  const auto repeat = WriteTestFile("repeat.txt", "1 0 0 0 0 0 0 1\n1.0 1 0 0 0 0 0 1\n");
  EXPECT_THAT(
      [&] { ReadTumTrajectory(repeat); },
      ThrowsMessage<InputError>(HasSubstr("repeat.txt:2: timestamp 1.000000000 is a repeat")));
  const Trajectory kept = ReadTumTrajectory(repeat, {.drop_duplicate_stamps = true});
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].T_world_x.translation().x(), 0.0);  // the first pose of the stamp stays
  // Dropping repeats does not excuse a stamp going back.
  EXPECT_THROW(ReadTumTrajectory(back, {.drop_duplicate_stamps = true}), InputError);
}

TEST(TumTrajectory, RejectsQuaternionsFarFromUnit) {
  const auto path = WriteTestFile("q.txt", "1 0 0 0 0 0 0 1.0009\n2 0 0 0 0 0 0 1.002\n");
  EXPECT_THAT([&] { ReadTumTrajectory(path); },
              ThrowsMessage<InputError>(HasSubstr("q.txt:2: quaternion norm is 1.002")));
  const auto zero = WriteTestFile("zero.txt", "1 0 0 0 0 0 0 0\n");
  EXPECT_THAT([&] { ReadTumTrajectory(zero); }, ThrowsMessage<InputError>(HasSubstr("zero.txt:1")));
}

TEST(TumTrajectory, MissingFileIsAnInputError) {
  EXPECT_THAT([] { ReadTumTrajectory("no/such/file.txt"); },
              ThrowsMessage<InputError>(HasSubstr("no/such/file.txt: cannot open file")));
}

TEST(TumTrajectory, ReadsEvoReferenceFiles) {
  const auto dir = SharedDataDir() / "evo_reference_trajectories";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no evo reference trajectories at " << dir;
  const Trajectory fr1 = ReadTumTrajectory(dir / "freiburg1_xyz-groundtruth.txt");
  ASSERT_EQ(fr1.size(), 3000u);
  EXPECT_EQ(fr1.front().t_ns, 1305031098665900000);
  EXPECT_NEAR(fr1.front().T_world_x.translation().z(), 1.6380, 1e-12);
  // 1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 -0.3311 -0.3986 (norm 1 - 5e-6).
  const Eigen::Quaterniond q = fr1.front().T_world_x.rotation().quaternion();
  EXPECT_NEAR(std::abs(q.dot(Eigen::Quaterniond(-0.3986, 0.6132, 0.5962, -0.3311).normalized())),
              1.0, 1e-12);
  EXPECT_EQ(ReadTumTrajectory(dir / "fr2_desk_ORB.txt").size(), 2893u);
}

TEST(TumTrajectory, EvoGroundTruthWithARepeatedStampNeedsTheOption) {
  const auto path = SharedDataDir() / "evo_reference_trajectories" / "fr2_desk_groundtruth.txt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no fr2/desk ground truth at " << path;
  EXPECT_THAT([&] { ReadTumTrajectory(path); },
              ThrowsMessage<InputError>(HasSubstr("fr2_desk_groundtruth.txt:10863: timestamp "
                                                  "1311868229.576000000 is a repeat")));
  EXPECT_EQ(ReadTumTrajectory(path, {.drop_duplicate_stamps = true}).size(), 20956u);
}

}  // namespace
}  // namespace mavis::io
