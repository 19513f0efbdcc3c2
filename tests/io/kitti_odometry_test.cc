#include "mavis/io/kitti_odometry.h"

#include <filesystem>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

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

constexpr char kIdentityPose[] = "1 0 0 0 0 1 0 0 0 0 1 0\n";

// The calib.txt of KITTI odometry sequence 07, plus a Tr line.
constexpr char kCalib07[] =
    "P0: 7.070912000000e+02 0.000000000000e+00 6.018873000000e+02 0.000000000000e+00 "
    "0.000000000000e+00 7.070912000000e+02 1.831104000000e+02 0.000000000000e+00 "
    "0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 0.000000000000e+00\n"
    "P1: 7.070912000000e+02 0.000000000000e+00 6.018873000000e+02 -3.798145000000e+02 "
    "0.000000000000e+00 7.070912000000e+02 1.831104000000e+02 0.000000000000e+00 "
    "0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 0.000000000000e+00\n"
    "P2: 7.070912000000e+02 0.000000000000e+00 6.018873000000e+02 4.688783000000e+01 "
    "0.000000000000e+00 7.070912000000e+02 1.831104000000e+02 1.178601000000e-01 "
    "0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 6.203223000000e-03\n"
    "Tr: 0 -1 0 0.1 0 0 -1 0.2 1 0 0 0.3\n";

TEST(KittiPoses, RoundTripWithin1e9) {
  Rng rng(/*seed=*/5);
  std::vector<SE3d> poses;
  for (int i = 0; i < 100; ++i) poses.push_back(RandomPose(rng, 500.0));
  const auto path = TestTempDir() / "poses.txt";
  WriteKittiPoses(path, poses);
  const std::vector<SE3d> read = ReadKittiPoses(path);
  ASSERT_EQ(read.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_THAT(read[i].matrix3x4(), MatrixNear(poses[i].matrix3x4(), 1e-9));
  }
}

TEST(KittiPoses, ReorthonormalisesSlightlyOffRotations) {
  // 7 significant digits, as KITTI prints them: |R R^T - I| ~ 1e-7.
  const auto path = WriteTestFile("poses.txt",
                                  "9.999978e-01 5.272628e-04 -2.066935e-03 -4.690294e-02 "
                                  "-5.296506e-04 9.999992e-01 -1.154865e-03 -2.839928e-02 "
                                  "2.066324e-03 1.155958e-03 9.999971e-01 8.586941e-01\n");
  const std::vector<SE3d> poses = ReadKittiPoses(path);
  ASSERT_EQ(poses.size(), 1u);
  const Eigen::Matrix3d R = poses[0].rotation().matrix();
  EXPECT_THAT((R * R.transpose()).eval(), MatrixNear(Eigen::Matrix3d::Identity(), 1e-14));
  EXPECT_NEAR(R(0, 1), 5.272628e-04, 1e-6);
  EXPECT_THAT(poses[0].translation(),
              MatrixNear(Eigen::Vector3d(-4.690294e-02, -2.839928e-02, 8.586941e-01), 0.0));
}

TEST(KittiPoses, RejectsBadLines) {
  const auto count =
      WriteTestFile("count.txt", std::string(kIdentityPose) + "1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_THAT([&] { ReadKittiPoses(count); },
              ThrowsMessage<InputError>(HasSubstr("count.txt:2: expected 12 fields, got 11")));
  const auto scaled = WriteTestFile("scaled.txt", "1.1 0 0 0 0 1.1 0 0 0 0 1.1 0\n");
  EXPECT_THAT([&] { ReadKittiPoses(scaled); },
              ThrowsMessage<InputError>(HasSubstr("scaled.txt:1: not a rotation matrix")));
  const auto mirror =
      WriteTestFile("mirror.txt", std::string(kIdentityPose) + "-1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT(
      [&] { ReadKittiPoses(mirror); },
      ThrowsMessage<InputError>(HasSubstr("mirror.txt:2: not a rotation matrix: det(R) < 0")));
  const auto nan = WriteTestFile("nan.txt", "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT([&] { ReadKittiPoses(nan); }, ThrowsMessage<InputError>(HasSubstr("nan.txt:1")));
}

TEST(KittiTimes, RoundTripIsExactAndOrderIsChecked) {
  const std::vector<Timestamp> stamps = {0, 103875200, 207894100, 114'000'000'001};
  const auto path = TestTempDir() / "times.txt";
  WriteKittiTimes(path, stamps);
  EXPECT_EQ(ReadKittiTimes(path), stamps);
  EXPECT_EQ(ReadKittiTimes(WriteTestFile("e.txt", "0.000000e+00\n1.038752e-01\n")),
            (std::vector<Timestamp>{0, 103875200}));
  const auto back = WriteTestFile("back.txt", "0.0\n0.2\n0.1\n");
  EXPECT_THAT([&] { ReadKittiTimes(back); }, ThrowsMessage<InputError>(HasSubstr("back.txt:3")));
}

TEST(KittiCalibration, ReadsProjectionsBaselinesAndTr) {
  const KittiCalibration calib = ReadKittiCalibration(WriteTestFile("calib.txt", kCalib07));
  ASSERT_EQ(calib.cameras.size(), 3u);
  EXPECT_EQ(calib.camera(3), nullptr);
  EXPECT_EQ(calib.camera0.camera_model, "pinhole");
  EXPECT_EQ(calib.camera0.distortion_model, "none");
  EXPECT_EQ(calib.camera0.intrinsics,
            (std::vector<double>{707.0912, 707.0912, 601.8873, 183.1104}));
  EXPECT_TRUE(calib.camera0.distortion.empty());
  EXPECT_DOUBLE_EQ(calib.camera(0)->baseline_m, 0.0);
  EXPECT_NEAR(calib.camera(1)->baseline_m, 379.8145 / 707.0912, 1e-12);
  // P2 = K [I | t]: t = K^-1 p4 with p4 = (46.88783, 0.1178601, 0.006203223).
  const double tz = 6.203223e-03;
  const Eigen::Vector3d t2((46.88783 - 601.8873 * tz) / 707.0912,
                           (0.1178601 - 183.1104 * tz) / 707.0912, tz);
  EXPECT_THAT(calib.camera(2)->t_cami_cam0, MatrixNear(t2, 1e-12));
  ASSERT_TRUE(calib.T_cam0_velo.has_value());
  EXPECT_THAT(*calib.T_cam0_velo * Eigen::Vector3d(1, 0, 0),
              MatrixNear(Eigen::Vector3d(0.1, 0.2, 1.3), 1e-12));
}

TEST(KittiCalibration, RejectsMissingP0SkewAndNonProjections) {
  const auto no_p0 = WriteTestFile("calib.txt", "P1: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT([&] { ReadKittiCalibration(no_p0); },
              ThrowsMessage<InputError>(HasSubstr("calib.txt: no P0 line")));
  const auto skew = WriteTestFile("skew.txt", "P0: 700 3 600 0 0 700 180 0 0 0 1 0\n");
  EXPECT_THAT([&] { ReadKittiCalibration(skew); },
              ThrowsMessage<InputError>(HasSubstr("skew.txt:1: P0 has skew")));
  const auto bad = WriteTestFile("bad.txt", "# c\nP0: 700 0 600 0 0 700 180 0 0 0 2 0\n");
  EXPECT_THAT([&] { ReadKittiCalibration(bad); },
              ThrowsMessage<InputError>(HasSubstr("bad.txt:2: P0 is not a rectified projection")));
  const auto colon = WriteTestFile("colon.txt", "P0 700 0 600 0 0 700 180 0 0 0 1 0\n");
  EXPECT_THAT([&] { ReadKittiCalibration(colon); },
              ThrowsMessage<InputError>(HasSubstr("colon.txt:1: expected 'KEY: values'")));
  const auto twice =
      WriteTestFile("twice.txt", "P0: 7 0 6 0 0 7 1 0 0 0 1 0\nP0: 7 0 6 0 0 7 1 0 0 0 1 0\n");
  EXPECT_THAT([&] { ReadKittiCalibration(twice); },
              ThrowsMessage<InputError>(HasSubstr("twice.txt:2: P0 appears twice")));
}

// A sequence folder with `num_images` tiny images and `num_times` stamps.
std::filesystem::path MakeSequence(int num_images, int num_times) {
  const auto dir = TestTempDir() / "sequences" / "00";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "image_0");
  WriteTestFile("sequences/00/calib.txt", kCalib07);
  std::string times;
  for (int i = 0; i < num_times; ++i) times += fmt::format("{:e}\n", 0.1 * i);
  WriteTestFile("sequences/00/times.txt", times);
  const cv::Mat image(4, 6, CV_8UC1, cv::Scalar(7));
  for (int i = 0; i < num_images; ++i) {
    cv::imwrite((dir / "image_0" / fmt::format("{:06d}.png", i)).string(), image);
  }
  return dir;
}

TEST(KittiSequence, StopsAtTheLastImageAndCutsTimesAndPoses) {
  const auto dir = MakeSequence(/*num_images=*/3, /*num_times=*/5);
  std::string poses;
  for (int i = 0; i < 5; ++i) poses += fmt::format("1 0 0 {} 0 1 0 0 0 0 1 0\n", i);
  const auto poses_path = WriteTestFile("poses/00.txt", poses);
  const KittiSequence seq = ReadKittiSequence(dir, poses_path);
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(seq.frames[2].index, 2);
  EXPECT_EQ(seq.frames[2].t_ns, 200'000'000);
  EXPECT_EQ(seq.frames[2].image.filename(), "000002.png");
  EXPECT_EQ(seq.calibration.camera0.width, 6);
  EXPECT_EQ(seq.calibration.camera0.height, 4);
  ASSERT_EQ(seq.ground_truth.size(), 3u);
  EXPECT_EQ(seq.ground_truth[2].t_ns, 200'000'000);
  EXPECT_EQ(seq.ground_truth[2].T_world_x.translation().x(), 2.0);
  EXPECT_THAT(seq.note, HasSubstr("times.txt has 5 stamps; using the first 3"));
  EXPECT_TRUE(ReadKittiSequence(dir).ground_truth.empty());
}

TEST(KittiSequence, RejectsGapsAndTooFewStamps) {
  const auto dir = MakeSequence(/*num_images=*/3, /*num_times=*/2);
  EXPECT_THAT(
      [&] { ReadKittiSequence(dir); },
      ThrowsMessage<InputError>(HasSubstr("times.txt: has 2 stamps, but image_0 has 3 images")));
  std::filesystem::remove(dir / "image_0" / "000001.png");
  EXPECT_THAT([&] { ReadKittiSequence(dir); },
              ThrowsMessage<InputError>(HasSubstr("000001.png: missing, but 000002.png exists")));
  const auto few = MakeSequence(/*num_images=*/3, /*num_times=*/3);
  const auto poses = WriteTestFile("poses/00.txt", std::string(kIdentityPose) + kIdentityPose);
  EXPECT_THAT(
      [&] { ReadKittiSequence(few, poses); },
      ThrowsMessage<InputError>(HasSubstr("00.txt: has 2 poses, but image_0 has 3 images")));
}

TEST(KittiSequence, ReadsTheSequence07Clip) {
  const auto root = SharedDataDir() / "kitti_odometry_07_clip";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no KITTI 07 clip at " << root;
  EXPECT_EQ(ReadKittiTimes(root / "sequences/07/times.txt").size(), 1101u);
  const std::vector<SE3d> all_poses = ReadKittiPoses(root / "poses/07.txt");
  ASSERT_EQ(all_poses.size(), 1101u);
  const KittiSequence seq = ReadKittiSequence(root / "sequences/07", root / "poses/07.txt");
  ASSERT_EQ(seq.frames.size(), 160u);
  EXPECT_EQ(seq.frames.back().image.filename(), "000159.png");
  EXPECT_EQ(seq.frames[1].t_ns, 103875200);  // 1.038752e-01 s
  EXPECT_EQ(seq.calibration.camera0.intrinsics[0], 707.0912);
  EXPECT_EQ(seq.calibration.camera0.intrinsics[2], 601.8873);
  EXPECT_EQ(seq.calibration.camera0.width, 1226);
  EXPECT_EQ(seq.calibration.camera0.height, 370);
  EXPECT_NEAR(seq.calibration.camera(1)->baseline_m, 0.537, 1e-3);
  ASSERT_EQ(seq.ground_truth.size(), 160u);
  EXPECT_THAT(seq.ground_truth[159].T_world_x, PoseNear(all_poses[159], 0.0));
  // The README: the clip ends 16.534 s in, heading about -7 degrees, 78.6 m from the start.
  EXPECT_NEAR(ToSeconds(seq.frames.back().t_ns), 16.534, 1e-3);
  EXPECT_NEAR(seq.ground_truth.back().T_world_x.translation().norm(), 78.6, 0.1);
  EXPECT_THAT(seq.note, HasSubstr("1101"));
}

TEST(KittiPoses, ReadsEvoKitti00) {
  const auto dir = SharedDataDir() / "evo_reference_trajectories";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no evo reference trajectories at " << dir;
  const std::vector<SE3d> gt = ReadKittiPoses(dir / "KITTI_00_gt.txt");
  ASSERT_EQ(gt.size(), 4541u);
  EXPECT_THAT(gt[1].translation(),
              MatrixNear(Eigen::Vector3d(-4.690294e-02, -2.839928e-02, 8.586941e-01), 0.0));
  EXPECT_EQ(ReadKittiPoses(dir / "KITTI_00_ORB.txt").size(), 4541u);
  EXPECT_EQ(ReadKittiTimes(dir / "KITTI_00_gt_times.txt").size(), 4541u);
}

}  // namespace
}  // namespace mavis::io
