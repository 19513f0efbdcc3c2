#include "mavis/io/euroc_sensor_yaml.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "euroc_test_data.h"
#include "mavis/base/errors.h"
#include "test_support.h"

namespace mavis::io {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::MatrixNear;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::WriteTestFile;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

TEST(EurocSensorYaml, ReadsCameraCalibration) {
  const auto yaml = WriteTestFile("cam0/sensor.yaml", testing::CameraYamlText());
  const CameraCalibration cam = ReadEurocCameraYaml(yaml, "cam0");
  EXPECT_EQ(cam.name, "cam0");
  EXPECT_DOUBLE_EQ(cam.rate_hz, 20.0);
  ASSERT_NE(cam.camera, nullptr);
  EXPECT_EQ(cam.camera->model_name(), "pinhole-radtan");
  EXPECT_EQ(cam.camera->width(), 16);
  EXPECT_EQ(cam.camera->height(), 12);
  const CameraParameters p = cam.camera->parameters();
  EXPECT_EQ(p.intrinsics, (std::vector<double>{458.654, 457.296, 367.215, 248.375}));
  EXPECT_EQ(p.distortion,
            (std::vector<double>{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05}));
  EXPECT_NEAR(cam.T_body_cam.translation().x(), -0.0216401454975, 1e-15);
  EXPECT_NEAR(cam.T_body_cam.translation().y(), -0.064676986768, 1e-15);
  EXPECT_NEAR(cam.T_body_cam.translation().z(), 0.00981073058949, 1e-15);
  EXPECT_NEAR(cam.T_body_cam.rotation().matrix()(0, 1), -0.999880929698, 1e-9);
}

TEST(EurocSensorYaml, ReadsImuCalibration) {
  const auto yaml = WriteTestFile("imu0/sensor.yaml", testing::ImuYamlText());
  const ImuCalibration imu = ReadEurocImuYaml(yaml);
  EXPECT_EQ(imu.name, "imu0");
  EXPECT_DOUBLE_EQ(imu.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(imu.noise.gyro_noise_density, 1.6968e-04);
  EXPECT_DOUBLE_EQ(imu.noise.gyro_random_walk, 1.9393e-05);
  EXPECT_DOUBLE_EQ(imu.noise.accel_noise_density, 2.0e-3);
  EXPECT_DOUBLE_EQ(imu.noise.accel_random_walk, 3.0e-3);
  EXPECT_THAT(imu.T_body_imu.matrix(), MatrixNear(Eigen::Matrix4d::Identity(), 0.0));
}

TEST(EurocSensorYaml, ReadsTheSharedSample) {
  const fs::path mav0 = SharedDataDir() / "euroc_v1_01_micro" / "mav0";
  if (!fs::exists(mav0)) GTEST_SKIP() << "no EuRoC sample at " << mav0;
  const CameraCalibration cam1 = ReadEurocCameraYaml(mav0 / "cam1" / "sensor.yaml", "cam1");
  EXPECT_EQ(cam1.camera->parameters().intrinsics,
            (std::vector<double>{457.587, 456.134, 379.999, 255.238}));
  EXPECT_EQ(cam1.camera->parameters().distortion,
            (std::vector<double>{-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05}));
  Eigen::Matrix4d T;
  T << 0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556,  //
      0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024,     //
      -0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038,   //
      0.0, 0.0, 0.0, 1.0;
  EXPECT_THAT(cam1.T_body_cam.matrix(), MatrixNear(T, 1e-9));
  const EurocSensorYaml gt = ReadEurocSensorYaml(
      mav0 / "state_groundtruth_estimate0" / "sensor.yaml", "state_groundtruth_estimate0");
  EXPECT_EQ(gt.kind, EurocSensorKind::kGroundTruth);
  EXPECT_EQ(gt.sensor_type, "visual-inertial");
}

TEST(EurocSensorYaml, MalformedYamlNamesFileAndLine) {
  // Line 9 has an unclosed flow sequence; the directive on line 1 must not shift the count.
  const auto yaml = WriteTestFile("bad/sensor.yaml",
                                  Replace(testing::ImuYamlText(), "  data: [1.0, 0.0, 0.0, 0.0,",
                                          "  data: [1.0, 0.0, {0.0, 0.0,"));
  try {
    ReadEurocImuYaml(yaml);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad/sensor.yaml:"));
    EXPECT_GE(e.line(), 10);
    EXPECT_LE(e.line(), 14);
  }
  const auto tab = WriteTestFile("tab/sensor.yaml", "%YAML:1.0\nsensor_type: imu\nrate_hz: [200\n");
  EXPECT_THAT([&] { ReadEurocImuYaml(tab); },
              ThrowsMessage<InputError>(HasSubstr("tab/sensor.yaml:")));
}

TEST(EurocSensorYaml, ValueErrorsNameTheirLine) {
  const auto rate = WriteTestFile("rate/sensor.yaml",
                                  Replace(testing::ImuYamlText(), "rate_hz: 200", "rate_hz: fast"));
  EXPECT_THAT([&] { ReadEurocImuYaml(rate); },
              ThrowsMessage<InputError>(
                  HasSubstr("rate/sensor.yaml:14: rate_hz: 'fast' is not a finite number")));
  const auto nan = WriteTestFile(
      "nan/sensor.yaml", Replace(testing::ImuYamlText(), "gyroscope_random_walk: 1.9393e-05",
                                 "gyroscope_random_walk: .nan"));
  EXPECT_THAT([&] { ReadEurocImuYaml(nan); },
              ThrowsMessage<InputError>(HasSubstr("nan/sensor.yaml:18: gyroscope_random_walk")));
  const auto intrinsics = WriteTestFile(
      "intr/sensor.yaml", Replace(testing::CameraYamlText(), "[458.654, 457.296, 367.215, 248.375]",
                                  "[458.654, 457.296]"));
  EXPECT_THAT([&] { ReadEurocCameraYaml(intrinsics); },
              ThrowsMessage<InputError>(HasSubstr(
                  "intr/sensor.yaml:19: intrinsics (fu fv cu cv): expected 4 values, got 2")));
}

TEST(EurocSensorYaml, MissingKeyIsNamed) {
  const auto yaml = WriteTestFile(
      "nokey/sensor.yaml",
      Replace(testing::ImuYamlText(), "accelerometer_random_walk: 3.0000e-3", "other: 1"));
  EXPECT_THAT([&] { ReadEurocImuYaml(yaml); },
              ThrowsMessage<InputError>(
                  HasSubstr("nokey/sensor.yaml: missing key 'accelerometer_random_walk'")));
}

TEST(EurocSensorYaml, UnknownCameraModelNamesItsLine) {
  const auto yaml =
      WriteTestFile("omni/sensor.yaml", testing::CameraYamlText("omni", "radial-tangential"));
  EXPECT_THAT([&] { ReadEurocCameraYaml(yaml); },
              ThrowsMessage<InputError>(
                  AllOf(HasSubstr("omni/sensor.yaml:18:"), HasSubstr("camera_model 'omni'"))));
  const auto dist =
      WriteTestFile("dist/sensor.yaml", testing::CameraYamlText("pinhole", "polynomial"));
  EXPECT_THAT(
      [&] { ReadEurocCameraYaml(dist); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("dist/sensor.yaml:20:"), HasSubstr("polynomial"))));
}

TEST(EurocSensorYaml, RejectsTbsThatIsNotARotation) {
  // Scaling the first row by 1.01 leaves a matrix that is no rotation.
  const auto scaled = WriteTestFile(
      "scaled/sensor.yaml",
      Replace(testing::CameraYamlText(), "[0.0148655429818, -0.999880929698, 0.00414029679422,",
              "[0.0150142, -1.00988, 0.00418170,"));
  EXPECT_THAT([&] { ReadEurocCameraYaml(scaled); },
              ThrowsMessage<InputError>(
                  AllOf(HasSubstr("scaled/sensor.yaml:10: T_BS"), HasSubstr("not orthonormal"))));
  // A reflection: identity with z flipped.
  const auto mirror =
      WriteTestFile("mirror/sensor.yaml",
                    Replace(testing::ImuYamlText(), "0.0, 0.0, 1.0, 0.0,", "0.0, 0.0, -1.0, 0.0,"));
  EXPECT_THAT([&] { ReadEurocImuYaml(mirror); },
              ThrowsMessage<InputError>(HasSubstr("mirror/sensor.yaml:10: T_BS: the rotation part "
                                                  "has determinant -1")));
  const auto bottom =
      WriteTestFile("bottom/sensor.yaml",
                    Replace(testing::ImuYamlText(), "0.0, 0.0, 0.0, 1.0]", "0.0, 0.0, 1.0, 1.0]"));
  EXPECT_THAT([&] { ReadEurocImuYaml(bottom); },
              ThrowsMessage<InputError>(HasSubstr("T_BS: the last row must be 0 0 0 1")));
  const auto short_data = WriteTestFile(
      "short/sensor.yaml", Replace(testing::ImuYamlText(), "0.0, 0.0, 0.0, 1.0]", "0.0, 0.0]"));
  EXPECT_THAT([&] { ReadEurocImuYaml(short_data); },
              ThrowsMessage<InputError>(
                  HasSubstr("short/sensor.yaml:10: T_BS.data: expected 16 values, got 14")));
}

TEST(EurocSensorYaml, CollectingModeReportsEveryBadField) {
  std::string text = testing::CameraYamlText("omni", "radial-tangential");
  text = Replace(text, "rate_hz: 20", "rate_hz: -20");
  text = Replace(text, "resolution: [16, 12]", "resolution: [16.5, 12]");
  const auto yaml = WriteTestFile("many/sensor.yaml", text);
  IssueLog log(IssueLog::Mode::kCollect);
  const EurocSensorYaml sensor = ReadEurocSensorYaml(yaml, "cam0", log);
  EXPECT_EQ(sensor.kind, EurocSensorKind::kCamera);
  EXPECT_EQ(sensor.camera.camera, nullptr);
  ASSERT_EQ(log.num_errors(), 2);  // the model is only tried once the fields are good
  EXPECT_EQ(log.issues()[0].line, 17);
  EXPECT_EQ(log.issues()[1].line, 16);
}

TEST(EurocSensorYaml, KindFromSensorTypeOrName) {
  EXPECT_EQ(EurocSensorKindFromName("cam3"), EurocSensorKind::kCamera);
  EXPECT_EQ(EurocSensorKindFromName("imu1"), EurocSensorKind::kImu);
  EXPECT_EQ(EurocSensorKindFromName("leica0"), EurocSensorKind::kPosition);
  EXPECT_EQ(EurocSensorKindFromName("state_groundtruth_estimate0"), EurocSensorKind::kGroundTruth);
  EXPECT_EQ(EurocSensorKindFromName("pointcloud0"), EurocSensorKind::kOther);
  EXPECT_EQ(EurocSensorKindFromName("sonar0"), EurocSensorKind::kRange);
  EXPECT_EQ(EurocSensorKindFromName("altimeter1"), EurocSensorKind::kAltitude);
  EXPECT_EQ(EurocSensorKindFromName("navdata0"), EurocSensorKind::kNavdata);
  EXPECT_EQ(EurocSensorKindFromName("cam0_depth"), EurocSensorKind::kDepth);
  EXPECT_EQ(EurocSensorKindFromName("_depth"), EurocSensorKind::kOther);
  EXPECT_STREQ(EurocSensorKindName(EurocSensorKind::kRange), "range");
  EXPECT_STREQ(EurocSensorKindName(EurocSensorKind::kDepth), "depth");
  const auto yaml = WriteTestFile("weird/sensor.yaml", testing::ImuYamlText());
  EXPECT_EQ(ReadEurocSensorYaml(yaml, "weird").kind, EurocSensorKind::kImu);
}

TEST(EurocSensorYaml, ReadsTheExtendedSensorTypes) {
  const std::string tbs =
      "T_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n";
  IssueLog log;
  const EurocSensorYaml sonar = ParseEurocSensorYaml(
      "%YAML:1.0\nsensor_type: range\n" + tbs + "rate_hz: 25\n", "x/sensor.yaml", "x", log);
  EXPECT_EQ(sonar.kind, EurocSensorKind::kRange);
  EXPECT_EQ(sonar.rate_hz, 25.0);
  EXPECT_EQ(sonar.T_body_sensor.translation().x(), 0.5);
  EXPECT_EQ(ParseEurocSensorYaml("sensor_type: altimeter\n" + tbs, "a.yaml", "x", log).kind,
            EurocSensorKind::kAltitude);
  EXPECT_EQ(ParseEurocSensorYaml("sensor_type: navdata\n" + tbs, "a.yaml", "x", log).kind,
            EurocSensorKind::kNavdata);

  // A depth camera: the camera keys plus depth_scale, which is required.
  const std::string depth_text =
      Replace(testing::CameraYamlText(), "sensor_type: camera", "sensor_type: depth");
  const EurocSensorYaml depth =
      ParseEurocSensorYaml(depth_text + "depth_scale: 1000.0\n", "d.yaml", "cam0_depth", log);
  EXPECT_EQ(depth.kind, EurocSensorKind::kDepth);
  EXPECT_EQ(depth.depth_scale, 1000.0);
  ASSERT_NE(depth.camera.camera, nullptr);
  EXPECT_EQ(depth.camera.camera->width(), 16);
  EXPECT_EQ(depth.camera.name, "cam0_depth");
  EXPECT_THAT(
      [&] { ParseEurocSensorYaml(depth_text, "cam0_depth/sensor.yaml", "cam0_depth", log); },
      ThrowsMessage<InputError>(HasSubstr("cam0_depth/sensor.yaml: missing key 'depth_scale'")));
  EXPECT_THAT(
      [&] {
        ParseEurocSensorYaml(depth_text + "depth_scale: -1\n", "cam0_depth/sensor.yaml",
                             "cam0_depth", log);
      },
      ThrowsMessage<InputError>(
          HasSubstr("cam0_depth/sensor.yaml:22: depth_scale: -1 must be > 0")));
}

}  // namespace
}  // namespace mavis::io
