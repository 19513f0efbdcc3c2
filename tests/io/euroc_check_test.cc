#include "mavis/io/euroc_check.h"

#include <filesystem>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "euroc_test_data.h"
#include "mavis/base/errors.h"
#include "mavis/io/euroc_csv.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/euroc_describe.h"
#include "test_support.h"

namespace mavis::io {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::TestTempDir;
using ::testing::HasSubstr;

std::vector<std::string> Lines(const EurocCheckReport& report) {
  std::vector<std::string> lines;
  for (const auto& issue : report.issues) lines.push_back(issue.ToString());
  return lines;
}

TEST(CheckEurocDataset, SharedSampleIsUsableWithItsKnownWarnings) {
  const fs::path dir = SharedDataDir() / "euroc_v1_01_micro";
  if (!fs::exists(dir / "mav0")) GTEST_SKIP() << "no EuRoC sample at " << dir;
  // Decoding all 190 images takes a second; the synthetic tests cover decoding.
  const EurocCheckReport report = CheckEurocDataset(dir, {.decode_images = false});
  EXPECT_TRUE(report.usable()) << ::testing::PrintToString(Lines(report));
  EXPECT_EQ(report.num_errors, 0);
  // 4 missing cam1 images (data.csv lines 97..100) and the ground truth without data.csv.
  EXPECT_EQ(report.num_warnings, 5) << ::testing::PrintToString(Lines(report));
  EXPECT_THAT(Lines(report), ::testing::Contains(HasSubstr(
                                 "cam1/data.csv:97: image data/1403715278012143104.png does not "
                                 "exist")));
  EXPECT_THAT(Lines(report),
              ::testing::Contains(HasSubstr("state_groundtruth_estimate0/data.csv: missing")));
  EXPECT_EQ(report.Summary(), "usable: 0 errors, 5 warnings");
}

TEST(CheckEurocDataset, ListsEveryProblemWithoutStopping) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "broken");
  const fs::path mav0 = dir / "mav0";
  // imu0: a NaN on line 5, a duplicate on line 9, a gap (samples 40..59 removed).
  std::string imu = testing::ImuCsvText(100);
  std::vector<std::string> rows;
  for (std::size_t pos = 0; pos < imu.size();) {
    const std::size_t end = imu.find('\n', pos);
    rows.push_back(imu.substr(pos, end - pos));
    pos = end + 1;
  }
  rows[4] = fmt::format("{},nan,0,0,0,0,9.8", testing::kT0 + 3 * testing::kImuPeriodNs);
  rows[8] = rows[7];
  rows.erase(rows.begin() + 41, rows.begin() + 61);
  std::string text;
  for (const auto& r : rows) text += r + "\n";
  testing::WriteText(mav0 / "imu0/data.csv", text);
  // cam0: unknown model; cam1: a missing image and a corrupt one.
  testing::WriteText(mav0 / "cam0/sensor.yaml", testing::CameraYamlText("omni"));
  fs::remove(mav0 / "cam1/data" / fmt::format("{}.png", testing::kT0 + testing::kCameraPeriodNs));
  testing::WriteText(
      mav0 / "cam1/data" / fmt::format("{}.png", testing::kT0 + 5 * testing::kCameraPeriodNs),
      "garbage");
  // ground truth: T_BS scaled.
  testing::WriteText(mav0 / "state_groundtruth_estimate0/sensor.yaml",
                     "%YAML:1.0\nsensor_type: visual-inertial\nT_BS:\n  cols: 4\n  rows: 4\n  "
                     "data: [2,0,0,0, 0,2,0,0, 0,0,2,0, 0,0,0,1]\n");

  const EurocCheckReport report = CheckEurocDataset(dir);
  const auto lines = Lines(report);
  EXPECT_FALSE(report.usable());
  EXPECT_EQ(report.num_errors, 5) << ::testing::PrintToString(lines);
  // The missing image; 4 gaps: 21 periods in imu0, and 2 periods where the reader drops a row
  // (the NaN, the duplicate, the missing image); imu0's rate, 22 % low.
  EXPECT_EQ(report.num_warnings, 6) << ::testing::PrintToString(lines);
  using ::testing::Contains;
  EXPECT_THAT(lines, Contains(HasSubstr("cam0/sensor.yaml:18: cannot make a camera")));
  EXPECT_THAT(lines, Contains(HasSubstr("cam1/data.csv:3: image data/")));  // missing: warning
  EXPECT_THAT(lines,
              Contains(AllOf(HasSubstr("cam1/data.csv:7: image"), HasSubstr("cannot be decoded"))));
  EXPECT_THAT(lines, Contains(HasSubstr("imu0/data.csv:5: column 2: 'nan'")));
  EXPECT_THAT(lines, Contains(HasSubstr("imu0/data.csv:9: column 1: duplicated timestamp")));
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("imu0/data.csv:42: gap of 0.1050 s"),
                                    HasSubstr("21.0 periods"))));
  EXPECT_THAT(lines, Contains(HasSubstr("imu0/data.csv:6: gap of 0.0100 s")));
  EXPECT_THAT(lines, Contains(HasSubstr("cam1/data.csv:4: gap of 0.1000 s")));
  EXPECT_THAT(lines, Contains(HasSubstr("imu0/data.csv: imu0: measured rate 155.556 Hz")));
  EXPECT_THAT(lines, Contains(HasSubstr("state_groundtruth_estimate0/sensor.yaml:6: T_BS")));
  EXPECT_EQ(report.Summary(), "not usable: 5 errors, 6 warnings");
  for (const auto& issue : report.issues) {
    EXPECT_EQ(issue.severity == IssueSeverity::kWarning,
              issue.message.find("gap") != std::string::npos ||
                  issue.message.find("measured rate") != std::string::npos ||
                  issue.message.find("does not exist") != std::string::npos)
        << issue.ToString();
  }
}

TEST(CheckEurocDataset, CapsTheIssuesOfOneFile) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "flood");
  std::string imu = "#header\n";
  for (int i = 0; i < 50; ++i) imu += "1,2,3\n";
  testing::WriteText(dir / "mav0/imu0/data.csv", imu);
  const EurocCheckReport report = CheckEurocDataset(dir, {.max_issues_per_file = 5});
  EXPECT_EQ(report.num_errors, 50);
  ASSERT_EQ(report.issues.size(), 6u);
  EXPECT_THAT(report.issues.back().ToString(),
              HasSubstr("imu0/data.csv: ... and 45 more problems in this file"));
}

TEST(CheckEurocDataset, NotADatasetIsOneError) {
  const EurocCheckReport report = CheckEurocDataset(TestTempDir() / "nothing_here");
  EXPECT_FALSE(report.usable());
  ASSERT_EQ(report.issues.size(), 1u);
  EXPECT_THAT(report.issues[0].ToString(), HasSubstr("no such folder"));
}

TEST(CheckEurocDataset, WrongImageSizeIsAnError) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "size");
  testing::WriteText(dir / "mav0/cam1/sensor.yaml",
                     testing::CameraYamlText("pinhole", "radial-tangential", 32, 12));
  const EurocCheckReport report = CheckEurocDataset(dir);
  EXPECT_EQ(report.num_errors, 10);
  EXPECT_THAT(report.issues[0].ToString(), HasSubstr("is 16x12, sensor.yaml says 32x12"));
  EXPECT_TRUE(CheckEurocDataset(dir, {.decode_images = false}).usable());
}

TEST(CheckEurocDataset, TheExtendedStreamsOfAGoodExportAreUsable) {
  const fs::path root = testing::WriteExtendedEuroc(TestTempDir() / "extended_good");
  const EurocCheckReport report = CheckEurocDataset(root);
  EXPECT_EQ(report.Summary(), "usable: 0 errors, 0 warnings")
      << ::testing::PrintToString(Lines(report));
}

TEST(CheckEurocDataset, CatchesBadRowsInTheExtendedStreams) {
  const fs::path root = testing::WriteExtendedEuroc(TestTempDir() / "extended_bad");
  const fs::path mav0 = root / "mav0";
  auto stamp = [](Timestamp period, int i) { return testing::kT0 + i * period; };
  // Sample i is on line i + 2.
  testing::ReplaceLine(mav0 / "sonar0/data.csv", 5, fmt::format("{},1.3,1", testing::kT0 + 1));
  testing::ReplaceLine(mav0 / "sonar0/data.csv", 8,
                       fmt::format("{},1.6,2", stamp(testing::kRangePeriodNs, 6)));
  testing::ReplaceLine(mav0 / "sonar0/data.csv", 9,
                       fmt::format("{},3.5,0", stamp(testing::kRangePeriodNs, 7)));
  testing::ReplaceLine(mav0 / "altimeter0/data.csv", 4,
                       fmt::format("{},nan", stamp(testing::kAltitudePeriodNs, 2)));
  testing::ReplaceLine(
      mav0 / "navdata0/data.csv", 3,
      fmt::format("{},0.1,-0.2,0,inf,0.02,0.3,2", stamp(testing::kNavdataPeriodNs, 1)));
  const EurocDataset good =
      ReadEurocDataset(root, {.skip_sensors = {"sonar0", "altimeter0", "navdata0"}});
  fs::remove(good.depth_cameras[0].frames[5].image_path);
  cv::imwrite(good.depth_cameras[0].frames[6].image_path.string(), cv::Mat(12, 16, CV_8UC1));

  const EurocCheckReport report = CheckEurocDataset(root);
  const auto lines = Lines(report);
  using ::testing::Contains;
  EXPECT_THAT(lines, Contains(HasSubstr(fmt::format(
                         "sonar0/data.csv:5: column 1: timestamp {} is before {} on line 4",
                         testing::kT0 + 1, stamp(testing::kRangePeriodNs, 2)))));
  EXPECT_THAT(lines,
              Contains(HasSubstr("sonar0/data.csv:8: column 3: valid must be 0 or 1, got 2")));
  EXPECT_THAT(lines, Contains(HasSubstr("sonar0/data.csv:9: dropout (valid 0) with range 3.5 m")));
  EXPECT_THAT(lines, Contains(HasSubstr("altimeter0/data.csv:4: column 2: 'nan'")));
  EXPECT_THAT(lines, Contains(HasSubstr("navdata0/data.csv:3: column 5: 'inf'")));
  EXPECT_THAT(lines, Contains(HasSubstr(fmt::format(
                         "cam0_depth/data.csv:7: depth image data/{}.png does not exist",
                         stamp(testing::kCameraPeriodNs, 5)))));
  EXPECT_THAT(lines, Contains(AllOf(HasSubstr("cam0_depth/data.csv:8: depth image"),
                                    HasSubstr("is 8-bit with 1 channel(s), expected 16-bit"))));
  EXPECT_EQ(report.num_errors, 6) << ::testing::PrintToString(lines);
  // The dropout's range; gaps where rows went: sonar (3 and 6: 2 periods each), altimeter (2),
  // navdata (1), cam0_depth (5).
  EXPECT_EQ(report.num_warnings, 6) << ::testing::PrintToString(lines);
  EXPECT_EQ(report.Summary(), "not usable: 6 errors, 6 warnings");

  // The reader refuses the same dataset at its first problem, and a missing depth PNG alone.
  EXPECT_THROW(ReadEurocDataset(root), InputError);
  EXPECT_THAT(
      [&] {
        ReadEurocDataset(root, {.skip_sensors = {"sonar0", "altimeter0", "navdata0"}});
      },
      ::testing::ThrowsMessage<InputError>(HasSubstr("cam0_depth/data.csv:7: depth image")));
}

TEST(CheckEurocDataset, DepthWithoutItsScaleIsAnError) {
  const fs::path root = testing::WriteExtendedEuroc(TestTempDir() / "extended_scale");
  const fs::path yaml = root / "mav0/cam0_depth/sensor.yaml";
  std::string text = ReadEurocTextFile(yaml);
  text.replace(text.find("depth_scale: 1000"), 17, "depth_scale: 0");
  testing::WriteText(yaml, text);
  const EurocCheckReport report = CheckEurocDataset(root);
  EXPECT_EQ(report.num_errors, 1);
  EXPECT_THAT(Lines(report), ::testing::Contains(AllOf(HasSubstr("cam0_depth/sensor.yaml:"),
                                                       HasSubstr("depth_scale: 0 must be > 0"))));
}

TEST(CheckEurocMavFolders, ChecksEveryVehicleOfARoot) {
  const fs::path root = TestTempDir() / "check_mavs";
  fs::remove_all(root);
  testing::WriteExtendedEuroc(root, "mav0");
  testing::WriteExtendedEuroc(root, "mav1", 1.0);
  testing::ReplaceLine(root / "mav1/altimeter0/data.csv", 3, "1,2");
  const std::vector<EurocCheckReport> reports = CheckEurocMavFolders(root);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].path, root / "mav0");
  EXPECT_TRUE(reports[0].usable());
  EXPECT_EQ(reports[1].path, root / "mav1");
  EXPECT_EQ(reports[1].num_errors, 1);
  EXPECT_THAT(reports[1].issues[0].ToString(),
              HasSubstr("mav1/altimeter0/data.csv:3: column 1: timestamp 1 is before"));
  // The default single check reads mav0 only; mav_folder picks another.
  EXPECT_TRUE(CheckEurocDataset(root).usable());
  EXPECT_FALSE(CheckEurocDataset(root, {.mav_folder = "mav1"}).usable());
  // A mav folder itself, or no dataset: one report.
  ASSERT_EQ(CheckEurocMavFolders(root / "mav1").size(), 1u);
  EXPECT_EQ(CheckEurocMavFolders(root / "mav1")[0].num_errors, 1);
  const auto absent = CheckEurocMavFolders(root / "absent");
  ASSERT_EQ(absent.size(), 1u);
  EXPECT_THAT(absent[0].issues[0].ToString(), HasSubstr("no such folder"));
}

TEST(DescribeEurocDataset, DescribesTheExtendedStreams) {
  const fs::path root = testing::WriteExtendedEuroc(TestTempDir() / "extended_describe");
  const EurocDescription d = DescribeEurocDataset(root);
  ASSERT_EQ(d.streams.size(), 6u);
  EXPECT_EQ(d.streams[2].name, "sonar0");
  EXPECT_EQ(d.streams[2].kind, EurocSensorKind::kRange);
  EXPECT_EQ(d.streams[2].timing.count, 10u);
  EXPECT_NEAR(d.streams[2].timing.measured_rate_hz, 25.0, 1e-9);
  EXPECT_THAT(d.streams[2].calibration, HasSubstr("8 of 10 ranges valid (80.0 %)"));
  EXPECT_EQ(d.streams[3].kind, EurocSensorKind::kAltitude);
  EXPECT_EQ(d.streams[4].kind, EurocSensorKind::kNavdata);
  EXPECT_EQ(d.streams[5].kind, EurocSensorKind::kDepth);
  EXPECT_THAT(d.streams[5].calibration,
              HasSubstr("16-bit depth, 1000 per m; pinhole-radtan 16x12"));
  const std::string text = d.ToText();
  EXPECT_THAT(text, HasSubstr("altimeter0"));
  EXPECT_THAT(text, HasSubstr("navdata0"));
  EXPECT_THAT(text, HasSubstr("cam0_depth"));
}

TEST(DescribeEurocDataset, CountsRatesAndSpans) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "describe");
  const EurocDescription d = DescribeEurocDataset(dir);
  ASSERT_EQ(d.streams.size(), 4u);
  const EurocStreamDescription& cam0 = d.streams[0];
  EXPECT_EQ(cam0.name, "cam0");
  EXPECT_EQ(cam0.timing.count, 10u);
  EXPECT_NEAR(cam0.timing.duration_s, 0.45, 1e-12);
  EXPECT_NEAR(cam0.timing.measured_rate_hz, 20.0, 1e-9);
  EXPECT_DOUBLE_EQ(cam0.timing.declared_rate_hz, 20.0);
  EXPECT_THAT(cam0.calibration, HasSubstr("pinhole-radtan 16x12"));
  const EurocStreamDescription& imu = d.streams[2];
  EXPECT_EQ(imu.timing.count, 100u);
  EXPECT_NEAR(imu.timing.measured_rate_hz, 200.0, 1e-9);
  EXPECT_THAT(imu.calibration, HasSubstr("gyro noise 0.00016968"));
  EXPECT_EQ(d.start_ns, testing::kT0);
  EXPECT_EQ(d.end_ns, testing::kT0 + 99 * testing::kImuPeriodNs);
  const std::string text = d.ToText();
  EXPECT_THAT(text, HasSubstr("span 1403715273.262142976 .. 1403715273.757142976 s (0.495 s)"));
  EXPECT_THAT(text, HasSubstr("state_groundtruth_estimate0"));
}

TEST(StreamTiming, FindsGapsAgainstDeclaredOrMedianPeriod) {
  const std::vector<Timestamp> t = {0, 10, 20, 30, 46, 56, 100};
  const StreamTiming declared = ComputeStreamTiming(t, 1e8, 1.5);  // period 10 ns
  EXPECT_EQ(declared.gap_indices, (std::vector<std::size_t>{4, 6}));
  EXPECT_NEAR(declared.max_interval_s, 44e-9, 1e-18);
  const StreamTiming median = ComputeStreamTiming(t, 0.0, 1.5);
  EXPECT_NEAR(median.period_s, 10e-9, 1e-18);
  EXPECT_EQ(median.gap_indices, (std::vector<std::size_t>{4, 6}));
  EXPECT_EQ(ComputeStreamTiming({}, 0.0).count, 0u);
}

TEST(DescribeEurocDataset, DescribesTheSharedSample) {
  const fs::path dir = SharedDataDir() / "euroc_v1_01_micro";
  if (!fs::exists(dir / "mav0")) GTEST_SKIP() << "no EuRoC sample at " << dir;
  const EurocDescription d = DescribeEurocDataset(dir);
  ASSERT_EQ(d.streams.size(), 4u);
  EXPECT_EQ(d.streams[0].timing.count, 95u);
  EXPECT_NEAR(d.streams[0].timing.duration_s, 4.7, 1e-6);
  EXPECT_NEAR(d.streams[2].timing.duration_s, 145.595, 1e-3);
  EXPECT_NEAR(d.streams[2].timing.measured_rate_hz, 200.0, 0.01);
  EXPECT_TRUE(d.streams[2].timing.gap_indices.empty());
  EXPECT_EQ(d.warnings.size(), 5u);
}

}  // namespace
}  // namespace mavis::io
