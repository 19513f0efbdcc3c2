#include "mavis/io/euroc_csv.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "euroc_test_data.h"
#include "mavis/base/errors.h"
#include "test_support.h"

namespace mavis::io {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::WriteTestFile;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr const char* kImuHeader = "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n";

TEST(EurocCsv, ReadsImuRows) {
  const auto csv = WriteTestFile("imu.csv", testing::ImuCsvText(5));
  const std::vector<ImuSample> samples = ReadEurocImuCsv(csv);
  ASSERT_EQ(samples.size(), 5u);
  EXPECT_EQ(samples[3].t_ns, testing::kT0 + 3 * testing::kImuPeriodNs);
  EXPECT_DOUBLE_EQ(samples[3].omega_body.x(), 0.003);
  EXPECT_DOUBLE_EQ(samples[3].omega_body.y(), -0.006);
  EXPECT_DOUBLE_EQ(samples[3].omega_body.z(), 0.5);
  EXPECT_DOUBLE_EQ(samples[3].accel_body.x(), 9.81);
  EXPECT_DOUBLE_EQ(samples[3].accel_body.y(), 0.03);
  EXPECT_DOUBLE_EQ(samples[3].accel_body.z(), -0.1);
}

TEST(EurocCsv, AcceptsWindowsLineEndsAndHeaderWithoutHash) {
  const auto csv = WriteTestFile(
      "imu.csv", "timestamp,w_x,w_y,w_z,a_x,a_y,a_z\r\n1,0,0,0,0,0,9.8\r\n2,0,0,0,0,0,9.8\r\n");
  EXPECT_EQ(ReadEurocImuCsv(csv).size(), 2u);
}

TEST(EurocCsv, RejectsTruncatedLastLine) {
  std::string text = testing::ImuCsvText(4);
  text.resize(text.size() - 25);  // cut inside the last row, dropping its last fields
  const auto csv = WriteTestFile("imu.csv", text);
  EXPECT_THAT([&] { ReadEurocImuCsv(csv); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("imu.csv:5: expected 7 fields, got"),
                                              HasSubstr("ends in the middle of this line"))));
}

TEST(EurocCsv, RejectsOutOfOrderTimestampNamingBothStamps) {
  const auto csv =
      WriteTestFile("imu.csv", std::string(kImuHeader) +
                                   "20,0,0,0,0,0,9.8\n30,0,0,0,0,0,9.8\n25,0,0,0,0,0,9.8\n");
  EXPECT_THAT([&] { ReadEurocImuCsv(csv); },
              ThrowsMessage<InputError>(
                  HasSubstr("imu.csv:4: column 1: timestamp 25 is before 30 on line 3")));
}

TEST(EurocCsv, RejectsDuplicatedTimestamp) {
  const auto csv =
      WriteTestFile("imu.csv", std::string(kImuHeader) + "20,0,0,0,0,0,9.8\n20,0,0,0,0,0,9.8\n");
  EXPECT_THAT([&] { ReadEurocImuCsv(csv); },
              ThrowsMessage<InputError>(
                  HasSubstr("imu.csv:3: column 1: duplicated timestamp 20 (also on line 2)")));
}

TEST(EurocCsv, RejectsNan) {
  const auto csv =
      WriteTestFile("imu.csv", std::string(kImuHeader) + "20,0,0,0,0,0,9.8\n30,0,nan,0,0,0,9.8\n");
  EXPECT_THAT([&] { ReadEurocImuCsv(csv); },
              ThrowsMessage<InputError>(HasSubstr("imu.csv:3: column 3: 'nan'")));
}

TEST(EurocCsv, RejectsWrongColumnCount) {
  const auto csv =
      WriteTestFile("imu.csv", std::string(kImuHeader) + "20,0,0,0,0,0,9.8\n30,0,0,0,0,9.8\n");
  EXPECT_THAT([&] { ReadEurocImuCsv(csv); },
              ThrowsMessage<InputError>(HasSubstr("imu.csv:3: expected 7 fields, got 6")));
  const auto cam = WriteTestFile("cam.csv", "#t,f\n1,1.png,extra\n");
  EXPECT_THAT([&] { ReadEurocImageCsv(cam); },
              ThrowsMessage<InputError>(HasSubstr("cam.csv:2: expected 2 fields, got 3")));
}

TEST(EurocCsv, RejectsNegativeStampsAndJunk) {
  const auto neg = WriteTestFile("imu.csv", "-5,0,0,0,0,0,9.8\n");
  EXPECT_THAT([&] { ReadEurocImuCsv(neg); },
              ThrowsMessage<InputError>(HasSubstr("imu.csv:1: column 1: negative timestamp")));
  const auto junk = WriteTestFile("junk.csv", "5,0,0,0,0,0,9.8x\n");
  EXPECT_THAT([&] { ReadEurocImuCsv(junk); },
              ThrowsMessage<InputError>(HasSubstr("junk.csv:1: column 7: '9.8x'")));
}

TEST(EurocCsv, RejectsImageNamesLeavingTheDataFolder) {
  const auto cam = WriteTestFile("cam.csv", "#t,f\n1,../../etc/passwd\n");
  EXPECT_THAT([&] { ReadEurocImageCsv(cam); },
              ThrowsMessage<InputError>(HasSubstr("cam.csv:2: column 2:")));
}

TEST(EurocCsv, MissingFileNamesThePath) {
  EXPECT_THAT([&] { ReadEurocImuCsv("no/such/imu.csv"); },
              ThrowsMessage<InputError>(HasSubstr("no/such/imu.csv: cannot open file")));
}

TEST(EurocCsv, CollectingModeReportsEveryBadRowAndKeepsTheRest) {
  const auto csv = WriteTestFile("imu.csv", std::string(kImuHeader) +
                                                "10,0,0,0,0,0,9.8\n"    // 2 ok
                                                "20,0,0,0,0,9.8\n"      // 3 short
                                                "30,0,0,0,0,0,9.8\n"    // 4 ok
                                                "30,0,0,0,0,0,9.8\n"    // 5 duplicate
                                                "25,0,0,0,0,0,9.8\n"    // 6 out of order
                                                "40,0,inf,0,0,0,9.8\n"  // 7 inf
                                                "50,0,0,0,0,0,9.8\n");  // 8 ok
  IssueLog log(IssueLog::Mode::kCollect);
  std::vector<std::int64_t> lines;
  const std::vector<ImuSample> samples = ReadEurocImuCsv(csv, log, &lines);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[2].t_ns, 50);
  EXPECT_EQ(lines, (std::vector<std::int64_t>{2, 4, 8}));
  ASSERT_EQ(log.num_errors(), 4);
  EXPECT_EQ(log.issues()[0].line, 3);
  EXPECT_EQ(log.issues()[1].line, 5);
  EXPECT_EQ(log.issues()[2].line, 6);
  EXPECT_THAT(log.issues()[2].ToString(), HasSubstr("timestamp 25 is before 30 on line 4"));
  EXPECT_EQ(log.issues()[3].line, 7);
}

TEST(EurocCsv, ReadsGroundTruthColumns) {
  const auto csv = WriteTestFile(
      "gt.csv",
      "#t,p,q,v,bw,ba\n"
      "100,1,2,3,0.7071067811865476,0,0,0.7071067811865476,0.1,0.2,0.3,-1,-2,-3,4,5,6\n");
  const std::vector<GroundTruthSample> gt = ReadEurocGroundTruthCsv(csv);
  ASSERT_EQ(gt.size(), 1u);
  EXPECT_EQ(gt[0].t_ns, 100);
  EXPECT_THAT(gt[0].T_world_body.translation(),
              ::mavis::testing::MatrixNear(Eigen::Vector3d(1, 2, 3), 0.0));
  // q = (w, x, y, z) = rotation of 90 deg about z: x axis -> y axis.
  EXPECT_THAT(gt[0].T_world_body.rotation() * Eigen::Vector3d::UnitX(),
              ::mavis::testing::MatrixNear(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_THAT(gt[0].v_world_body, ::mavis::testing::MatrixNear(Eigen::Vector3d(0.1, 0.2, 0.3), 0));
  EXPECT_THAT(gt[0].gyro_bias, ::mavis::testing::MatrixNear(Eigen::Vector3d(-1, -2, -3), 0));
  EXPECT_THAT(gt[0].accel_bias, ::mavis::testing::MatrixNear(Eigen::Vector3d(4, 5, 6), 0));
}

TEST(EurocCsv, RejectsGroundTruthQuaternionFarFromUnit) {
  const auto csv = WriteTestFile("gt.csv", "100,1,2,3,2,0,0,0,0.1,0.2,0.3,-1,-2,-3,4,5,6\n");
  EXPECT_THAT([&] { ReadEurocGroundTruthCsv(csv); },
              ThrowsMessage<InputError>(HasSubstr("gt.csv:1: column 5: quaternion (w x y z) has "
                                                  "norm 2")));
}

TEST(EurocCsv, ReadsRangesWithTheirValidFlag) {
  const auto csv = WriteTestFile("sonar0/data.csv",
                                 "#timestamp [ns],range [m],valid\n10,1.25,1\n20,0,0\n30,-4,0\n");
  const std::vector<RangeSample> r = ReadEurocRangeCsv(csv);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].t_ns, 10);
  EXPECT_EQ(r[0].range_m, 1.25);
  EXPECT_TRUE(r[0].valid);
  EXPECT_FALSE(r[1].valid);
  EXPECT_FALSE(r[2].valid);  // a dropout's range means nothing; the checker warns about it
}

TEST(EurocCsv, RejectsBadRanges) {
  const std::string header = "#timestamp [ns],range [m],valid\n";
  EXPECT_THAT(
      [&] { ReadEurocRangeCsv(WriteTestFile("sonar0/data.csv", header + "1,2,1\n2,2,2\n")); },
      ThrowsMessage<InputError>(
          HasSubstr("sonar0/data.csv:3: column 3: valid must be 0 or 1, got 2")));
  EXPECT_THAT([&] { ReadEurocRangeCsv(WriteTestFile("sonar0/data.csv", header + "1,2,true\n")); },
              ThrowsMessage<InputError>(HasSubstr("sonar0/data.csv:2: column 3: 'true'")));
  EXPECT_THAT(
      [&] { ReadEurocRangeCsv(WriteTestFile("sonar0/data.csv", header + "1,-0.5,1\n")); },
      ThrowsMessage<InputError>(HasSubstr("sonar0/data.csv:2: column 2: negative range -0.5 m")));
  EXPECT_THAT([&] { ReadEurocRangeCsv(WriteTestFile("sonar0/data.csv", header + "1,2\n")); },
              ThrowsMessage<InputError>(HasSubstr("sonar0/data.csv:2: expected 3 fields, got 2")));
}

TEST(EurocCsv, ReadsAltitudesAndNavdata) {
  const auto alt = ReadEurocAltitudeCsv(
      WriteTestFile("altimeter0/data.csv", "#timestamp [ns],altitude [m]\n5,-1.5\n6,2e-3\n"));
  ASSERT_EQ(alt.size(), 2u);
  EXPECT_EQ(alt[0].altitude_m, -1.5);
  EXPECT_EQ(alt[1].altitude_m, 2e-3);
  const auto nav = ReadEurocNavdataCsv(
      WriteTestFile("navdata0/data.csv", "#h\n7,0.5,-0.25,0,0.01,-0.02,3.1,1.75\n"));
  ASSERT_EQ(nav.size(), 1u);
  EXPECT_EQ(nav[0].t_ns, 7);
  EXPECT_EQ(nav[0].v_body, Eigen::Vector3d(0.5, -0.25, 0.0));
  EXPECT_EQ(nav[0].rpy_rad, Eigen::Vector3d(0.01, -0.02, 3.1));
  EXPECT_EQ(nav[0].altitude_m, 1.75);
  EXPECT_THAT(
      [&] { ReadEurocNavdataCsv(WriteTestFile("navdata0/data.csv", "#h\n7,0.5,-0.25,0,0.01\n")); },
      ThrowsMessage<InputError>(HasSubstr("navdata0/data.csv:2: expected 8 fields, got 5")));
  EXPECT_THAT([&] { ReadEurocAltitudeCsv(WriteTestFile("altimeter0/data.csv", "#h\n5,1\n4,1\n")); },
              ThrowsMessage<InputError>(
                  HasSubstr("altimeter0/data.csv:3: column 1: timestamp 4 is before 5")));
}

TEST(EurocCsv, ReadsPositions) {
  const auto csv = WriteTestFile("leica.csv", "#t,x,y,z\n5,1.5,-2.5,3.25\n");
  const auto p = ReadEurocPositionCsv(csv);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_THAT(p[0].p_world_sensor,
              ::mavis::testing::MatrixNear(Eigen::Vector3d(1.5, -2.5, 3.25), 0.0));
}

TEST(EurocCsv, ReadsV102GroundTruth) {
  const fs::path csv = SharedDataDir() / "evo_reference_trajectories" / "V102_groundtruth.csv";
  if (!fs::exists(csv)) GTEST_SKIP() << "no EuRoC V1_02 ground truth at " << csv;
  const std::vector<GroundTruthSample> gt = ReadEurocGroundTruthCsv(csv);
  ASSERT_EQ(gt.size(), 16702u);
  // First row: 1403715524907143168,0.515356,1.996773,0.971104,0.161996,0.789985,-0.205376,
  // 0.554528,-0.002276,-0.009616,-0.005214,-0.002153,0.020744,0.075806,-0.013337,0.103464,0.093086
  EXPECT_EQ(gt[0].t_ns, 1403715524907143168);
  EXPECT_THAT(gt[0].T_world_body.translation(),
              ::mavis::testing::MatrixNear(Eigen::Vector3d(0.515356, 1.996773, 0.971104), 1e-12));
  const Eigen::Quaterniond q = gt[0].T_world_body.rotation().quaternion();
  const double sign = q.w() > 0 ? 1.0 : -1.0;
  EXPECT_NEAR(sign * q.w(), 0.161996, 1e-5);
  EXPECT_NEAR(sign * q.x(), 0.789985, 1e-5);
  EXPECT_NEAR(sign * q.y(), -0.205376, 1e-5);
  EXPECT_NEAR(sign * q.z(), 0.554528, 1e-5);
  EXPECT_THAT(gt[0].v_world_body, ::mavis::testing::MatrixNear(
                                      Eigen::Vector3d(-0.002276, -0.009616, -0.005214), 1e-12));
  EXPECT_THAT(gt[0].gyro_bias,
              ::mavis::testing::MatrixNear(Eigen::Vector3d(-0.002153, 0.020744, 0.075806), 1e-12));
  EXPECT_THAT(gt[0].accel_bias,
              ::mavis::testing::MatrixNear(Eigen::Vector3d(-0.013337, 0.103464, 0.093086), 1e-12));
  for (std::size_t i = 1; i < gt.size(); ++i) ASSERT_GT(gt[i].t_ns, gt[i - 1].t_ns);
}

TEST(EurocCsv, ReadsOpenVinsGroundTruthOfTheMicroSample) {
  const fs::path csv =
      SharedDataDir() / "euroc_v1_01_micro" / "groundtruth_openvins" / "V1_01_easy.csv";
  if (!fs::exists(csv)) GTEST_SKIP() << "no OpenVINS ground truth at " << csv;
  const std::vector<GroundTruthSample> gt = ReadEurocGroundTruthCsv(csv);
  ASSERT_EQ(gt.size(), 2895u);
  EXPECT_EQ(gt[0].t_ns, 1403715273262142976);
  EXPECT_NEAR(gt[0].T_world_body.translation().x(), 0.878895, 1e-12);
}

}  // namespace
}  // namespace mavis::io
