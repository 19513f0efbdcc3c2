// mavis' extensions of the EuRoC/ASL layout: sonar, altimeter, navdata and depth streams and
// several vehicle folders (mav0, mav1, ...) in one root, written by EurocWriter and read back.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "euroc_test_data.h"
#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/io/euroc_csv.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/euroc_depth.h"
#include "mavis/io/euroc_writer.h"
#include "test_support.h"

namespace mavis::io {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::PoseNear;
using ::mavis::testing::RandomPose;
using ::mavis::testing::TestTempDir;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::int64_t BytesUnder(const fs::path& root) {
  std::int64_t bytes = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) bytes += static_cast<std::int64_t>(entry.file_size());
  }
  return bytes;
}

TEST(EurocStreams, RangeAltitudeAndNavdataRoundTripBitForBit) {
  Rng rng(/*seed=*/21);
  const fs::path root = TestTempDir() / "streams";
  fs::remove_all(root);
  const SE3d T_body_sonar = RandomPose(rng, 0.2);
  const SE3d T_body_altimeter = RandomPose(rng, 0.2);
  std::vector<RangeSample> ranges;
  std::vector<AltitudeSample> altitudes;
  std::vector<NavdataSample> navdata;
  std::int64_t bytes = 0;
  {
    EurocWriter writer(root);
    writer.AddRangeSensor("sonar0", T_body_sonar, 25.0);
    writer.AddAltimeter("altimeter0", T_body_altimeter, 50.0);
    writer.AddNavdata("navdata0", 15.0);
    for (int i = 0; i < 60; ++i) {
      const Timestamp t = testing::kT0 + i * 13'333'337;
      const bool valid = rng.Uniform(0.0, 1.0) > 0.2;
      ranges.push_back({t, valid ? rng.Uniform(0.2, 6.0) : 0.0, valid});
      EXPECT_TRUE(writer.Write(ranges.back()));
      altitudes.push_back({t + 1, rng.Gaussian(0.0, 10.0)});  // negative ones too
      EXPECT_TRUE(writer.Write(altitudes.back()));
      navdata.push_back(
          {.t_ns = t + 2,
           .v_body = Eigen::Vector3d(rng.Gaussian(0.0, 1.0), rng.Gaussian(0.0, 1.0), 0.0),
           .rpy_rad = rng.Gaussian3() * 0.3,
           .altitude_m = rng.Uniform(0.0, 3.0)});
      EXPECT_TRUE(writer.Write(navdata.back()));
    }
    ranges.push_back({testing::kT0 + 61 * 13'333'337, 1e-300, true});  // tiny but exact
    writer.Write(ranges.back());
    writer.Close();
    bytes = writer.bytes_written();
  }
  EXPECT_EQ(bytes, BytesUnder(root));

  const EurocDataset d = ReadEurocDataset(root);
  EXPECT_TRUE(d.warnings.empty()) << d.warnings.front().ToString();
  EXPECT_THAT(d.StreamNames(), ElementsAre("sonar0", "altimeter0", "navdata0"));
  ASSERT_EQ(d.ranges.size(), 1u);
  const EurocRangeStream& sonar = d.ranges[0];
  EXPECT_EQ(sonar.name, "sonar0");
  EXPECT_THAT(sonar.T_body_sensor, PoseNear(T_body_sonar, 1e-14));
  EXPECT_EQ(sonar.rate_hz, 25.0);
  ASSERT_EQ(sonar.samples.size(), ranges.size());
  int num_invalid = 0;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    EXPECT_EQ(sonar.samples[i].t_ns, ranges[i].t_ns);
    EXPECT_EQ(sonar.samples[i].range_m, ranges[i].range_m) << i;  // bit for bit
    EXPECT_EQ(sonar.samples[i].valid, ranges[i].valid) << i;
    num_invalid += ranges[i].valid ? 0 : 1;
  }
  EXPECT_GT(num_invalid, 5);  // both kinds of rows were written
  EXPECT_EQ(sonar.csv_lines.front(), 2);

  ASSERT_EQ(d.altitudes.size(), 1u);
  EXPECT_THAT(d.altitudes[0].T_body_sensor, PoseNear(T_body_altimeter, 1e-14));
  EXPECT_EQ(d.altitudes[0].rate_hz, 50.0);
  ASSERT_EQ(d.altitudes[0].samples.size(), altitudes.size());
  for (std::size_t i = 0; i < altitudes.size(); ++i) {
    EXPECT_EQ(d.altitudes[0].samples[i].t_ns, altitudes[i].t_ns);
    EXPECT_EQ(d.altitudes[0].samples[i].altitude_m, altitudes[i].altitude_m);
  }

  ASSERT_EQ(d.navdata.size(), 1u);
  EXPECT_EQ(d.navdata[0].rate_hz, 15.0);
  ASSERT_EQ(d.navdata[0].samples.size(), navdata.size());
  for (std::size_t i = 0; i < navdata.size(); ++i) {
    const NavdataSample& s = d.navdata[0].samples[i];
    EXPECT_EQ(s.t_ns, navdata[i].t_ns);
    EXPECT_EQ(s.v_body, navdata[i].v_body);
    EXPECT_EQ(s.rpy_rad, navdata[i].rpy_rad);
    EXPECT_EQ(s.altitude_m, navdata[i].altitude_m);
  }
  EXPECT_EQ(d.FindRange("sonar0"), &d.ranges[0]);
  EXPECT_EQ(d.FindAltitude("altimeter0"), &d.altitudes[0]);
  EXPECT_EQ(d.FindNavdata("navdata0"), &d.navdata[0]);
  EXPECT_EQ(d.FindRange("sonar1"), nullptr);

  // The files hold what docs/io.md promises.
  const std::string csv = ReadEurocTextFile(root / "mav0/sonar0/data.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "#timestamp [ns],range [m],valid");
  EXPECT_THAT(ReadEurocTextFile(root / "mav0/sonar0/sensor.yaml"), HasSubstr("sensor_type: range"));
  EXPECT_THAT(ReadEurocTextFile(root / "mav0/altimeter0/sensor.yaml"),
              HasSubstr("sensor_type: altimeter"));
  EXPECT_THAT(ReadEurocTextFile(root / "mav0/navdata0/data.csv"),
              HasSubstr("#timestamp [ns],v_x [m s^-1],v_y [m s^-1],v_z [m s^-1],roll [rad],"
                        "pitch [rad],yaw [rad],altitude [m]\n"));
}

TEST(EurocStreams, DropoutsAreWrittenWithRangeZero) {
  const fs::path root = TestTempDir() / "dropout";
  fs::remove_all(root);
  {
    EurocWriter writer(root);
    writer.AddRangeSensor();
    writer.Write(RangeSample{.t_ns = 10, .range_m = 4.5, .valid = false});
    writer.Write(RangeSample{.t_ns = 20, .range_m = 4.5, .valid = true});
  }
  EXPECT_EQ(ReadEurocTextFile(root / "mav0/sonar0/data.csv"),
            "#timestamp [ns],range [m],valid\n10,0,0\n20,4.5,1\n");
}

TEST(EurocStreams, WriteOfAKindWithoutStreamIsFalseAndWithSeveralIsABug) {
  const fs::path root = TestTempDir() / "kinds";
  fs::remove_all(root);
  EurocWriter writer(root);
  EXPECT_FALSE(writer.Write(RangeSample{.t_ns = 1}));
  EXPECT_FALSE(writer.Write(AltitudeSample{.t_ns = 1}));
  EXPECT_FALSE(writer.Write(NavdataSample{.t_ns = 1}));
  writer.AddRangeSensor("sonar0");
  writer.AddRangeSensor("sonar1");
  EXPECT_THROW(writer.Write(RangeSample{.t_ns = 1}), std::logic_error);
  EXPECT_NO_THROW(writer.Write("sonar1", RangeSample{.t_ns = 1, .range_m = 2.0}));
  EXPECT_THROW(writer.Write("sonar1", RangeSample{.t_ns = 1}), std::logic_error);  // not after
  writer.AddAltimeter();
  EXPECT_THROW(writer.Write(AltitudeSample{.t_ns = 5, .altitude_m = std::nan("")}),
               std::logic_error);
  EXPECT_THROW(writer.Write("sonar0", AltitudeSample{.t_ns = 5}), std::logic_error);  // wrong kind
}

TEST(EurocStreams, DepthIsMillimetresWithinHalfAMillimetre) {
  Rng rng(/*seed=*/5);
  const fs::path root = TestTempDir() / "depth";
  fs::remove_all(root);
  const CameraCalibration calibration = testing::SmallCamera("cam0_depth");
  std::vector<cv::Mat> written;
  std::int64_t bytes = 0;
  {
    EurocWriter writer(root);
    writer.AddDepthCamera(calibration);
    for (int k = 0; k < 3; ++k) {
      cv::Mat depth(12, 16, CV_32FC1);
      for (int r = 0; r < 12; ++r) {
        for (int c = 0; c < 16; ++c) depth.at<float>(r, c) = rng.Uniform(0.05, 65.0);
      }
      depth.at<float>(0, 0) = 0.0f;                                     // no depth
      depth.at<float>(0, 1) = 70.0f;                                    // beyond 65.535 m
      depth.at<float>(0, 2) = 65.535f;                                  // the largest depth
      depth.at<float>(0, 3) = -1.0f;                                    // behind: none
      depth.at<float>(0, 4) = std::numeric_limits<float>::quiet_NaN();  // none
      depth.at<float>(0, 5) = std::numeric_limits<float>::infinity();   // nothing hit: none
      depth.at<float>(0, 6) = 0.0004f;                                  // rounds to 0 mm
      depth.at<float>(0, 7) = 1.0f;                                     // exact
      written.push_back(depth);
      writer.WriteDepth("cam0_depth", testing::kT0 + k * testing::kCameraPeriodNs, depth);
    }
    writer.Close();
    bytes = writer.bytes_written();
  }
  EXPECT_EQ(bytes, BytesUnder(root));
  const EurocDataset d = ReadEurocDataset(root);
  EXPECT_TRUE(d.cameras.empty());  // cam0_depth is not a camera
  ASSERT_EQ(d.depth_cameras.size(), 1u);
  const EurocDepthStream& depth = d.depth_cameras[0];
  EXPECT_EQ(depth.name, "cam0_depth");
  EXPECT_EQ(depth.depth_scale, 1000.0);
  EXPECT_EQ(depth.rate_hz, 20.0);
  ASSERT_NE(depth.calibration.camera, nullptr);
  EXPECT_EQ(depth.calibration.camera->parameters().intrinsics,
            calibration.camera->parameters().intrinsics);
  EXPECT_EQ(depth.calibration.camera->parameters().distortion,
            calibration.camera->parameters().distortion);
  EXPECT_THAT(depth.calibration.T_body_cam, PoseNear(calibration.T_body_cam, 1e-14));
  EXPECT_THAT(depth.T_body_sensor, PoseNear(calibration.T_body_cam, 1e-14));
  EXPECT_THAT(ReadEurocTextFile(root / "mav0/cam0_depth/sensor.yaml"),
              AllOf(HasSubstr("sensor_type: depth"), HasSubstr("depth_scale: 1000\n")));
  ASSERT_EQ(depth.frames.size(), 3u);
  EXPECT_EQ(depth.frames[2].t_ns, testing::kT0 + 2 * testing::kCameraPeriodNs);
  EXPECT_EQ(depth.frames[2].image_path.filename(),
            fmt::format("{}.png", testing::kT0 + 2 * testing::kCameraPeriodNs));
  for (std::size_t k = 0; k < 3; ++k) {
    const cv::Mat raw = depth.LoadDepthRaw(k);
    ASSERT_EQ(raw.type(), CV_16UC1);
    const cv::Mat z = depth.LoadDepth(k);
    ASSERT_EQ(z.type(), CV_32FC1);
    ASSERT_EQ(z.size(), cv::Size(16, 12));
    const cv::Mat& in = written[k];
    EXPECT_EQ(z.at<float>(0, 0), 0.0f);
    EXPECT_EQ(raw.at<std::uint16_t>(0, 1), 65535);
    EXPECT_EQ(z.at<float>(0, 1), 65.535f);
    EXPECT_EQ(raw.at<std::uint16_t>(0, 2), 65535);
    for (int c = 3; c <= 6; ++c) EXPECT_EQ(raw.at<std::uint16_t>(0, c), 0) << c;
    EXPECT_EQ(z.at<float>(0, 7), 1.0f);
    double max_error_m = 0.0;
    for (int r = 1; r < 12; ++r) {
      for (int c = 0; c < 16; ++c) {
        const double error = std::abs(double{in.at<float>(r, c)} - double{z.at<float>(r, c)});
        max_error_m = std::max(max_error_m, error);
        EXPECT_EQ(raw.at<std::uint16_t>(r, c), std::lround(double{in.at<float>(r, c)} * 1000.0));
      }
    }
    // Half a millimetre of quantisation plus the float32 rounding of the result (< 4 um at 65 m).
    EXPECT_LE(max_error_m, 0.5e-3 + 4e-6);
    EXPECT_GT(max_error_m, 0.4e-3);  // 176 random depths: the quantisation is visible
  }
}

TEST(EurocStreams, DepthScaleOtherThanMillimetres) {
  const fs::path root = TestTempDir() / "depth_scale";
  fs::remove_all(root);
  {
    EurocWriter writer(root);
    writer.AddDepthCamera(testing::SmallCamera("cam1_depth"), 5000.0);  // 0.2 mm steps
    writer.WriteDepth("cam1_depth", 7, cv::Mat(12, 16, CV_32FC1, cv::Scalar(2.00013)));
  }
  const EurocDataset d = ReadEurocDataset(root);
  ASSERT_EQ(d.depth_cameras.size(), 1u);
  EXPECT_EQ(d.depth_cameras[0].depth_scale, 5000.0);
  EXPECT_EQ(d.depth_cameras[0].LoadDepthRaw(0).at<std::uint16_t>(3, 3), 10001);
  EXPECT_NEAR(d.depth_cameras[0].LoadDepth(0).at<float>(3, 3), 2.0002, 1e-6);
}

TEST(EurocStreams, DepthImagesThatAreNotSixteenBitAreInputErrors) {
  const fs::path root = testing::WriteExtendedEuroc(TestTempDir() / "depth8");
  const EurocDataset d = ReadEurocDataset(root);
  ASSERT_EQ(d.depth_cameras.size(), 1u);
  cv::imwrite(d.depth_cameras[0].frames[2].image_path.string(), cv::Mat(12, 16, CV_8UC1));
  EXPECT_THAT([&] { d.depth_cameras[0].LoadDepth(2); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("cam0_depth/data.csv:4: depth image"),
                                              HasSubstr("is 8-bit with 1 channel(s)"))));
}

TEST(EurocStreams, TwoVehicleFoldersAreReadSeparately) {
  const fs::path root = TestTempDir() / "two_mavs";
  fs::remove_all(root);
  testing::WriteExtendedEuroc(root, "mav0", 0.0);
  testing::WriteExtendedEuroc(root, "mav1", 0.5);
  EXPECT_THAT(ListEurocMavFolders(root), ElementsAre(root / "mav0", root / "mav1"));

  const EurocDataset mav0 = ReadEurocDataset(root);  // the root reads mav0 by default
  const EurocDataset mav1 = ReadEurocDataset(root, {.mav_folder = "mav1"});
  const EurocDataset direct = ReadEurocDataset(root / "mav1");
  EXPECT_EQ(mav0.mav0_dir, root / "mav0");
  EXPECT_EQ(mav1.mav0_dir, root / "mav1");
  EXPECT_EQ(direct.mav0_dir, root / "mav1");
  const std::vector<std::string> names = {"cam0",       "imu0",     "sonar0",
                                          "altimeter0", "navdata0", "cam0_depth"};
  EXPECT_EQ(mav0.StreamNames(), names);
  EXPECT_EQ(mav1.StreamNames(), names);
  for (const EurocDataset* d : {&mav0, &mav1, &direct}) {
    EXPECT_TRUE(d->warnings.empty());
    ASSERT_EQ(d->ranges[0].samples.size(), 10u);
    ASSERT_EQ(d->altitudes[0].samples.size(), 20u);
    ASSERT_EQ(d->navdata[0].samples.size(), 4u);
    ASSERT_EQ(d->depth_cameras[0].frames.size(), 8u);
  }
  EXPECT_DOUBLE_EQ(mav0.ranges[0].samples[2].range_m, 1.2);
  EXPECT_DOUBLE_EQ(mav1.ranges[0].samples[2].range_m, 1.7);
  EXPECT_FALSE(mav1.ranges[0].samples[3].valid);
  EXPECT_EQ(direct.ranges[0].samples[2].range_m, mav1.ranges[0].samples[2].range_m);
  EXPECT_DOUBLE_EQ(mav0.altitudes[0].samples[4].altitude_m, 2.2);
  EXPECT_DOUBLE_EQ(mav1.altitudes[0].samples[4].altitude_m, 2.7);
  EXPECT_DOUBLE_EQ(mav1.navdata[0].samples[3].rpy_rad.z(), 0.9);
  EXPECT_NEAR(mav0.depth_cameras[0].LoadDepth(1).at<float>(0, 2), 1.12, 0.5e-3);
  EXPECT_NEAR(mav1.depth_cameras[0].LoadDepth(1).at<float>(0, 2), 1.62, 0.5e-3);
  EXPECT_EQ(mav0.cameras[0].LoadImage(3).at<std::uint8_t>(0, 0), 30);

  EXPECT_THAT([&] { ReadEurocDataset(root, {.mav_folder = "mav7"}); },
              ThrowsMessage<InputError>(HasSubstr("no mav7/ folder (the dataset has mav0, mav1)")));
  EXPECT_THROW(ReadEurocDataset(root, {.mav_folder = "../mav0"}), InvalidOptions);
}

TEST(EurocStreams, ListsMavFoldersInNumericOrder) {
  const fs::path root = TestTempDir() / "mav_list";
  fs::remove_all(root);
  for (const char* name : {"mav10", "mav2", "mav0", "mav1", "mavx", "mav", "cam0", "mav1_old"}) {
    fs::create_directories(root / name);
  }
  testing::WriteText(root / "mav3", "a file, not a folder");
  EXPECT_THAT(ListEurocMavFolders(root),
              ElementsAre(root / "mav0", root / "mav1", root / "mav2", root / "mav10"));
  EXPECT_TRUE(ListEurocMavFolders(root / "cam0").empty());
  EXPECT_THAT([&] { ListEurocMavFolders(root / "absent"); },
              ThrowsMessage<InputError>(HasSubstr("no such folder")));
}

TEST(EurocStreams, WriteEurocDatasetCopiesTheNewStreamsIntoAnotherMavFolder) {
  const fs::path source = testing::WriteExtendedEuroc(TestTempDir() / "copy_source", "mav0", 0.25);
  const EurocDataset d = ReadEurocDataset(source);
  const fs::path root = TestTempDir() / "copy_target";
  fs::remove_all(root);
  WriteEurocDataset(root, d, {.mav_folder = "mav3"});
  EXPECT_THAT(ListEurocMavFolders(root), ElementsAre(root / "mav3"));
  const EurocDataset copy = ReadEurocDataset(root / "mav3");
  EXPECT_EQ(copy.StreamNames(), d.StreamNames());
  ASSERT_EQ(copy.ranges[0].samples.size(), d.ranges[0].samples.size());
  for (std::size_t i = 0; i < d.ranges[0].samples.size(); ++i) {
    EXPECT_EQ(copy.ranges[0].samples[i].range_m, d.ranges[0].samples[i].range_m);
    EXPECT_EQ(copy.ranges[0].samples[i].valid, d.ranges[0].samples[i].valid);
  }
  EXPECT_EQ(copy.ranges[0].rate_hz, 25.0);
  EXPECT_THAT(copy.ranges[0].T_body_sensor, PoseNear(d.ranges[0].T_body_sensor, 1e-15));
  EXPECT_EQ(copy.altitudes[0].samples[7].altitude_m, d.altitudes[0].samples[7].altitude_m);
  EXPECT_EQ(copy.navdata[0].samples[2].v_body, d.navdata[0].samples[2].v_body);
  for (std::size_t k = 0; k < d.depth_cameras[0].frames.size(); ++k) {
    EXPECT_EQ(cv::norm(copy.depth_cameras[0].LoadDepthRaw(k), d.depth_cameras[0].LoadDepthRaw(k),
                       cv::NORM_INF),
              0.0);
  }
}

TEST(EurocDepth, QuantiseAndBack) {
  cv::Mat z(1, 6, CV_64FC1);
  z.at<double>(0, 0) = 0.0;
  z.at<double>(0, 1) = 0.0005;  // half a millimetre rounds away from zero
  z.at<double>(0, 2) = 1.2344;
  z.at<double>(0, 3) = 65.5342;
  z.at<double>(0, 4) = 1e9;
  z.at<double>(0, 5) = -3.0;
  const cv::Mat raw = QuantizeEurocDepth(z);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 1), 1);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 2), 1234);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 3), 65534);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 4), 65535);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 5), 0);
  const cv::Mat back = DequantizeEurocDepth(raw, 1000.0);
  EXPECT_EQ(back.at<float>(0, 2), 1.234f);
  EXPECT_EQ(back.at<float>(0, 0), 0.0f);
  EXPECT_THROW(QuantizeEurocDepth(cv::Mat(2, 2, CV_8UC1)), std::logic_error);
}

}  // namespace
}  // namespace mavis::io
