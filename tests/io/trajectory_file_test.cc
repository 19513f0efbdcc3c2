#include "mavis/io/trajectory_file.h"

#include <filesystem>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "test_support.h"

namespace mavis::io {
namespace {

using ::mavis::testing::MatrixNear;
using ::mavis::testing::PoseNear;
using ::mavis::testing::RandomPose;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::TestTempDir;
using ::mavis::testing::WriteTestFile;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(TrajectoryFile, DetectsEachFormat) {
  const auto tum = WriteTestFile("a.txt", "# tum\n1.5 1 2 3 0 0 0 1\n");
  const auto csv = WriteTestFile("b.csv", "#t,x,y,z,w,x,y,z\n1500000000,1,2,3,1,0,0,0,9,9\n");
  const auto kitti = WriteTestFile("c.txt", "1 0 0 1 0 1 0 2 0 0 1 3\n1 0 0 4 0 1 0 5 0 0 1 6\n");
  for (const auto& path : {tum, csv}) {
    const TrajectoryFileInfo info = ReadTrajectoryFile(path);
    ASSERT_EQ(info.trajectory.size(), 1u) << path;
    EXPECT_EQ(info.trajectory[0].t_ns, 1'500'000'000);
    EXPECT_THAT(info.trajectory[0].T_world_x.translation(),
                MatrixNear(Eigen::Vector3d(1, 2, 3), 0.0));
    EXPECT_TRUE(info.note.empty());
  }
  EXPECT_EQ(ReadTrajectoryFile(tum).format, TrajectoryFormat::kTum);
  EXPECT_EQ(ReadTrajectoryFile(csv).format, TrajectoryFormat::kEurocCsv);
  const TrajectoryFileInfo k = ReadTrajectoryFile(kitti);
  EXPECT_EQ(k.format, TrajectoryFormat::kKitti);
  ASSERT_EQ(k.trajectory.size(), 2u);
  EXPECT_EQ(k.trajectory[1].t_ns, 100'000'000);  // no times file: index * 0.1 s, and a note
  EXPECT_THAT(k.note, HasSubstr("index * 0.1 s"));
  EXPECT_THAT(k.trajectory[1].T_world_x.translation(), MatrixNear(Eigen::Vector3d(4, 5, 6), 0.0));
}

TEST(TrajectoryFile, KittiStampsComeFromTheTimesFile) {
  const auto kitti = WriteTestFile("c.txt", "1 0 0 1 0 1 0 2 0 0 1 3\n1 0 0 4 0 1 0 5 0 0 1 6\n");
  const auto times = WriteTestFile("times.txt", "0.0\n1.038752e-01\n0.2\n");
  const Trajectory t = ReadTrajectory(kitti, TrajectoryFormat::kAuto, times);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1].t_ns, 103875200);
  EXPECT_THAT(ReadTrajectoryFile(kitti, TrajectoryFormat::kKitti, times).note,
              HasSubstr("3 stamps for 2 poses"));
  const auto short_times = WriteTestFile("short.txt", "0.0\n");
  EXPECT_THAT([&] { ReadTrajectory(kitti, TrajectoryFormat::kKitti, short_times); },
              ThrowsMessage<InputError>(HasSubstr("short.txt: has 1 stamps for the 2 poses")));
}

TEST(TrajectoryFile, RoundTripsEveryFormat) {
  Rng rng(/*seed=*/3);
  Trajectory written;
  for (int i = 0; i < 50; ++i)
    written.push_back({1403715273262142976 + i * 5'000'123, RandomPose(rng)});
  for (const TrajectoryFormat format :
       {TrajectoryFormat::kTum, TrajectoryFormat::kEurocCsv, TrajectoryFormat::kKitti}) {
    const auto path = TestTempDir() / fmt::format("t_{}.txt", TrajectoryFormatName(format));
    WriteTrajectory(path, written, format);
    const TrajectoryFileInfo info = ReadTrajectoryFile(path);
    EXPECT_EQ(info.format, format);
    ASSERT_EQ(info.trajectory.size(), written.size());
    for (std::size_t i = 0; i < written.size(); ++i) {
      if (format != TrajectoryFormat::kKitti) {
        EXPECT_EQ(info.trajectory[i].t_ns, written[i].t_ns);
      }
      EXPECT_THAT(info.trajectory[i].T_world_x.matrix3x4(),
                  MatrixNear(written[i].T_world_x.matrix3x4(), 1e-9));
    }
  }
  const auto by_extension = TestTempDir() / "t.csv";
  WriteTrajectory(by_extension, written, TrajectoryFormat::kAuto);
  EXPECT_EQ(ReadTrajectoryFile(by_extension).format, TrajectoryFormat::kEurocCsv);
}

TEST(TrajectoryFile, ReadsCsvWithAPlainHeaderLine) {
  const auto csv = WriteTestFile("h.csv", "timestamp,px,py,pz,qw,qx,qy,qz\n10,0,0,0,1,0,0,0\n");
  EXPECT_EQ(ReadTrajectory(csv).size(), 1u);
}

TEST(TrajectoryFile, RejectsWhatItCannotRead) {
  const auto seven = WriteTestFile("seven.txt", "# c\n1 2 3 4 5 6 7\n");
  EXPECT_THAT(
      [&] { ReadTrajectory(seven); },
      ThrowsMessage<InputError>(HasSubstr("seven.txt:2: 7 fields: not a trajectory format")));
  const auto empty = WriteTestFile("empty.txt", "# nothing\n\n");
  EXPECT_THAT([&] { ReadTrajectory(empty); },
              ThrowsMessage<InputError>(HasSubstr("empty.txt: no data lines")));
  EXPECT_TRUE(ReadTrajectory(empty, TrajectoryFormat::kTum).empty());
  const auto csv = WriteTestFile("bad.csv", "#t\n1,0,0,0,1,0,0,0\n2,0,0,0,1,0,0\n");
  EXPECT_THAT([&] { ReadTrajectory(csv); },
              ThrowsMessage<InputError>(HasSubstr("bad.csv:3: expected at least 8 fields")));
  const auto order = WriteTestFile("order.csv", "2,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n");
  EXPECT_THAT([&] { ReadTrajectory(order); },
              ThrowsMessage<InputError>(HasSubstr("order.csv:2: timestamp 1 is not after")));
  const auto quat = WriteTestFile("quat.csv", "1,0,0,0,0.5,0,0,0\n");
  EXPECT_THAT([&] { ReadTrajectory(quat); },
              ThrowsMessage<InputError>(HasSubstr("quat.csv:1: quaternion norm")));
  const auto seconds = WriteTestFile("seconds.csv", "1.5,0,0,0,1,0,0,0\n");
  EXPECT_THAT(
      [&] { ReadTrajectory(seconds); },
      ThrowsMessage<InputError>(HasSubstr("seconds.csv:1: column 1: '1.5' is not an integer")));
  // An explicit format wins over detection.
  const auto tum = WriteTestFile("tum.txt", "1 0 0 0 0 0 0 1\n");
  EXPECT_THAT([&] { ReadTrajectory(tum, TrajectoryFormat::kKitti); },
              ThrowsMessage<InputError>(HasSubstr("tum.txt:1: expected 12 fields, got 8")));
}

TEST(TrajectoryFile, ParsesFormatNames) {
  EXPECT_EQ(ParseTrajectoryFormat("tum"), TrajectoryFormat::kTum);
  EXPECT_EQ(ParseTrajectoryFormat("euroc"), TrajectoryFormat::kEurocCsv);
  EXPECT_EQ(ParseTrajectoryFormat("csv"), TrajectoryFormat::kEurocCsv);
  EXPECT_EQ(ParseTrajectoryFormat("kitti"), TrajectoryFormat::kKitti);
  EXPECT_EQ(ParseTrajectoryFormat("auto"), TrajectoryFormat::kAuto);
  EXPECT_THROW(ParseTrajectoryFormat("ply"), UserError);
}

TEST(TrajectoryFile, ReadsRealFilesOfEachFormat) {
  const auto dir = SharedDataDir() / "evo_reference_trajectories";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no evo reference trajectories at " << dir;
  const TrajectoryFileInfo euroc = ReadTrajectoryFile(dir / "V102_groundtruth.csv");
  EXPECT_EQ(euroc.format, TrajectoryFormat::kEurocCsv);
  ASSERT_EQ(euroc.trajectory.size(), 16702u);
  // 1403715524907143168,0.515356,1.996773,0.971104,0.161996,0.789985,-0.205376,0.554528,...
  EXPECT_EQ(euroc.trajectory[0].t_ns, 1403715524907143168);
  EXPECT_THAT(euroc.trajectory[0].T_world_x.translation(),
              MatrixNear(Eigen::Vector3d(0.515356, 1.996773, 0.971104), 0.0));
  const Eigen::Quaterniond q(0.161996, 0.789985, -0.205376, 0.554528);
  EXPECT_THAT(euroc.trajectory[0].T_world_x,
              PoseNear(SE3d(q.normalized(), {0.515356, 1.996773, 0.971104}), 1e-12));

  const TrajectoryFileInfo tum = ReadTrajectoryFile(dir / "freiburg1_xyz-groundtruth.txt");
  EXPECT_EQ(tum.format, TrajectoryFormat::kTum);
  EXPECT_EQ(tum.trajectory.size(), 3000u);

  const Trajectory kitti = ReadTrajectory(dir / "KITTI_00_gt.txt", TrajectoryFormat::kAuto,
                                          dir / "KITTI_00_gt_times.txt");
  ASSERT_EQ(kitti.size(), 4541u);
  EXPECT_EQ(kitti[1].t_ns, 103735900);  // 1.037359e-01 s
}

TEST(TrajectoryFile, ReadsOpenVinsCsv) {
  const auto csv =
      SharedDataDir() / "euroc_v1_01_micro" / "groundtruth_openvins" / "V1_01_easy.csv";
  if (!std::filesystem::exists(csv)) GTEST_SKIP() << "no OpenVINS ground truth at " << csv;
  const Trajectory trajectory = ReadTrajectory(csv);
  ASSERT_EQ(trajectory.size(), 2895u);
  EXPECT_EQ(trajectory[0].t_ns, 1403715273262142976);
  EXPECT_THAT(trajectory[0].T_world_x.translation(),
              MatrixNear(Eigen::Vector3d(0.878895, 2.1834, 0.948427), 0.0));
}

}  // namespace
}  // namespace mavis::io
