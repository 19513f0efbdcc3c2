#include "mavis/io/kalibr_yaml.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/cameras/camera_factory.h"
#include "test_support.h"

namespace mavis::io {
namespace {

using ::mavis::testing::MatrixNear;
using ::mavis::testing::PoseNear;
using ::mavis::testing::RandomPose;
using ::mavis::testing::TestTempDir;
using ::mavis::testing::WriteTestFile;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Line numbers matter: the error tests below point at them.
constexpr char kCamchain[] =
    "cam0:\n"                                                                       // 1
    "  camera_model: pinhole\n"                                                     // 2
    "  distortion_model: radtan\n"                                                  // 3
    "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n"                          // 4
    "  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n"  // 5
    "  resolution: [752, 480]\n"                                                    // 6
    "  T_cam_imu:\n"                                                                // 7
    "  - [0, 1, 0, 0.1]\n"                                                          // 8
    "  - [-1, 0, 0, 0.2]\n"                                                         // 9
    "  - [0, 0, 1, 0.3]\n"                                                          // 10
    "  - [0, 0, 0, 1]\n"                                                            // 11
    "  timeshift_cam_imu: 0.005\n"                                                  // 12
    "  rostopic: /cam0/image_raw\n"                                                 // 13
    "cam1:\n"                                                                       // 14
    "  camera_model: pinhole\n"                                                     // 15
    "  distortion_model: equidistant\n"                                             // 16
    "  intrinsics: [457.587, 456.134, 379.999, 255.238]\n"                          // 17
    "  distortion_coeffs: [0.01, -0.02, 0.003, -0.0004]\n"                          // 18
    "  resolution: [752, 480]\n"                                                    // 19
    "  T_cn_cnm1:\n"                                                                // 20
    "  - [1, 0, 0, -0.11]\n"                                                        // 21
    "  - [0, 1, 0, 0]\n"                                                            // 22
    "  - [0, 0, 1, 0]\n"                                                            // 23
    "  - [0, 0, 0, 1]\n"                                                            // 24
    "  cam_overlaps: [0]\n";                                                        // 25

SE3d Cam0FromImu() {
  Eigen::Matrix4d T;
  T << 0, 1, 0, 0.1, -1, 0, 0, 0.2, 0, 0, 1, 0.3, 0, 0, 0, 1;
  return SE3d::FromMatrix(T);
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(KalibrCamchain, ReadsCamerasAndExtrinsics) {
  const std::vector<CameraCalibration> cams =
      ReadKalibrCamchain(WriteTestFile("camchain.yaml", kCamchain));
  ASSERT_EQ(cams.size(), 2u);
  EXPECT_EQ(cams[0].name, "cam0");
  EXPECT_EQ(cams[0].camera->model_name(), "pinhole-radtan");
  EXPECT_EQ(cams[1].camera->model_name(), "pinhole-equi");
  EXPECT_THAT(cams[0].camera->parameters().intrinsics,
              ElementsAre(458.654, 457.296, 367.215, 248.375));
  EXPECT_THAT(cams[0].camera->parameters().distortion,
              ElementsAre(-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05));
  EXPECT_EQ(cams[0].camera->width(), 752);
  EXPECT_EQ(cams[0].camera->height(), 480);
  EXPECT_DOUBLE_EQ(cams[0].time_offset_s, 0.005);
  EXPECT_DOUBLE_EQ(cams[1].time_offset_s, 0.0);
  // body = IMU: T_body_cam = T_cam_imu^-1; cam1 chains T_cn_cnm1 (cam1 0.11 m right of cam0).
  EXPECT_THAT(cams[0].T_body_cam, PoseNear(Cam0FromImu().inverse(), 1e-15));
  const SE3d T_cam1_cam0(SO3d(), Eigen::Vector3d(-0.11, 0, 0));
  EXPECT_THAT(cams[1].T_body_cam, PoseNear(Cam0FromImu().inverse() * T_cam1_cam0.inverse(), 1e-15));
  EXPECT_THAT(cams[0].T_body_cam.inverse() * cams[1].T_body_cam.translation(),
              MatrixNear(Eigen::Vector3d(0.11, 0, 0), 1e-15));
}

TEST(KalibrCamchain, CameraOnlyCalibrationTakesBodyAsCam0) {
  std::string text = kCamchain;
  text = Replace(text,
                 "  T_cam_imu:\n  - [0, 1, 0, 0.1]\n  - [-1, 0, 0, 0.2]\n  - [0, 0, 1, 0.3]\n  - "
                 "[0, 0, 0, 1]\n",
                 "");
  const std::vector<CameraCalibration> cams = ReadKalibrCamchain(WriteTestFile("c.yaml", text));
  ASSERT_EQ(cams.size(), 2u);
  EXPECT_THAT(cams[0].T_body_cam, PoseNear(SE3d(), 0.0));
  EXPECT_THAT(cams[1].T_body_cam.translation(), MatrixNear(Eigen::Vector3d(0.11, 0, 0), 1e-15));
}

TEST(KalibrCamchain, RoundTripWithin1e9) {
  Rng rng(/*seed=*/21);
  std::vector<CameraCalibration> cams(3);
  const char* models[] = {"radtan", "equidistant", "none"};
  for (int i = 0; i < 3; ++i) {
    CameraParameters p;
    p.distortion_model = models[i];
    p.intrinsics = {400 + rng.Uniform(), 401 + rng.Uniform(), 320 + rng.Uniform(),
                    240 + rng.Uniform()};
    if (i < 2) p.distortion = {rng.Uniform(-0.1, 0.1), rng.Uniform(-0.01, 0.01), 1e-4, -2e-5};
    p.width = 640;
    p.height = 480;
    cams[i].name = fmt::format("cam{}", i);
    cams[i].camera = CreateCamera(p);
    cams[i].T_body_cam = RandomPose(rng, 0.2);
    cams[i].time_offset_s = rng.Uniform(-0.01, 0.01);
  }
  const auto path = TestTempDir() / "camchain.yaml";
  WriteKalibrCamchain(path, cams);
  const std::vector<CameraCalibration> read = ReadKalibrCamchain(path);
  ASSERT_EQ(read.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(read[i].name, cams[i].name);
    EXPECT_EQ(read[i].camera->model_name(), cams[i].camera->model_name());
    EXPECT_EQ(read[i].camera->parameters().intrinsics, cams[i].camera->parameters().intrinsics);
    EXPECT_EQ(read[i].camera->parameters().distortion, cams[i].camera->parameters().distortion);
    EXPECT_EQ(read[i].camera->width(), 640);
    EXPECT_THAT(read[i].T_body_cam.matrix(), MatrixNear(cams[i].T_body_cam.matrix(), 1e-9));
    EXPECT_NEAR(read[i].time_offset_s, cams[i].time_offset_s, 1e-15);
  }
}

TEST(KalibrCamchain, MalformedYamlNamesTheLine) {
  const auto path = WriteTestFile(
      "bad.yaml", "cam0:\n  camera_model: pinhole\n  intrinsics: [1, 2\n  resolution: [1, 2]\n");
  EXPECT_THAT([&] { ReadKalibrCamchain(path); }, ThrowsMessage<InputError>(HasSubstr("bad.yaml:")));
  const auto tab = WriteTestFile("tab.yaml", "cam0:\n  camera_model: pinhole\n\tbad: 1\n");
  EXPECT_THAT([&] { ReadKalibrCamchain(tab); }, ThrowsMessage<InputError>(HasSubstr("tab.yaml:3")));
}

TEST(KalibrCamchain, MissingKeysAndWrongSizesNameTheLine) {
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(WriteTestFile(
            "m.yaml",
            Replace(kCamchain, "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n", "")));
      },
      ThrowsMessage<InputError>(HasSubstr("m.yaml:1: cam0: missing key 'intrinsics'")));
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(
            WriteTestFile("s.yaml", Replace(kCamchain, "367.215, 248.375]", "367.215]")));
      },
      ThrowsMessage<InputError>(HasSubstr("s.yaml:4: cam0.intrinsics needs 4 values, got 3")));
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(
            WriteTestFile("d.yaml", Replace(kCamchain, "0.003, -0.0004]", "0.003]")));
      },
      ThrowsMessage<InputError>(
          HasSubstr("d.yaml:18: cam1.distortion_coeffs needs 4 values, got 3")));
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(
            WriteTestFile("r.yaml", Replace(kCamchain, "[752, 480]", "[752, -480]")));
      },
      ThrowsMessage<InputError>(HasSubstr("r.yaml:6: cam0.resolution must be positive")));
  EXPECT_THAT(
      [] { ReadKalibrCamchain(WriteTestFile("n.yaml", Replace(kCamchain, "457.296", "abc"))); },
      ThrowsMessage<InputError>(
          HasSubstr("n.yaml:4: cam0.intrinsics[1]: 'abc' is not a finite number")));
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(
            WriteTestFile("c.yaml", Replace(kCamchain, "  T_cn_cnm1:", "  T_other:")));
      },
      ThrowsMessage<InputError>(
          HasSubstr("c.yaml:14: cam1: missing key 'T_cam_imu' or 'T_cn_cnm1'")));
  EXPECT_THAT(
      [] { ReadKalibrCamchain(WriteTestFile("k.yaml", std::string(kCamchain) + "imu0: {}\n")); },
      ThrowsMessage<InputError>(HasSubstr("k.yaml:26: unexpected key 'imu0'")));
  EXPECT_THAT(
      [] { ReadKalibrCamchain(WriteTestFile("g.yaml", Replace(kCamchain, "cam1:", "cam2:"))); },
      ThrowsMessage<InputError>(HasSubstr("g.yaml:14: cam2 without cam1")));
  EXPECT_THAT([] { ReadKalibrCamchain(WriteTestFile("e.yaml", "")); },
              ThrowsMessage<InputError>(HasSubstr("e.yaml: expected a map")));
}

TEST(KalibrCamchain, RejectsNonRotations) {
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(
            WriteTestFile("t.yaml", Replace(kCamchain, "[0, 0, 1, 0.3]", "[0, 0, 2, 0.3]")));
      },
      ThrowsMessage<InputError>(HasSubstr("t.yaml:8: cam0.T_cam_imu: not a rotation matrix")));
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(WriteTestFile(
            "l.yaml", Replace(kCamchain, "[0, 0, 0, 1]\n  time", "[0, 0, 1, 1]\n  time")));
      },
      ThrowsMessage<InputError>(
          HasSubstr("l.yaml:8: cam0.T_cam_imu last row must be [0, 0, 0, 1]")));
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(WriteTestFile("w.yaml", Replace(kCamchain, "  - [0, 1, 0, 0]\n", "")));
      },
      ThrowsMessage<InputError>(HasSubstr("w.yaml:21: cam1.T_cn_cnm1 must be a 4x4 matrix")));
}

TEST(KalibrCamchain, CameraFactoryErrorsGetTheCameraLine) {
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(WriteTestFile(
            "f.yaml",
            Replace(kCamchain, "distortion_model: equidistant", "distortion_model: fov")));
      },
      ThrowsMessage<InputError>(HasSubstr("f.yaml:14: cam1: unknown distortion model 'fov'")));
  EXPECT_THAT(
      [] {
        ReadKalibrCamchain(WriteTestFile(
            "o.yaml", Replace(kCamchain, "camera_model: pinhole\n  distortion_model: radtan",
                              "camera_model: omni\n  distortion_model: radtan")));
      },
      ThrowsMessage<InputError>(HasSubstr("o.yaml:1: cam0: unknown camera model 'omni'")));
}

constexpr char kImu[] =
    "imu0:\n"
    "  T_i_b:\n"
    "  - [1, 0, 0, 0.5]\n"
    "  - [0, 1, 0, 0]\n"
    "  - [0, 0, 1, 0]\n"
    "  - [0, 0, 0, 1]\n"
    "  accelerometer_noise_density: 0.002\n"
    "  accelerometer_random_walk: 0.003\n"
    "  gyroscope_noise_density: 0.00016968\n"
    "  gyroscope_random_walk: 1.9393e-05\n"
    "  model: calibrated\n"
    "  rostopic: /imu0\n"
    "  time_offset: 0.0\n"
    "  update_rate: 200.0\n";

TEST(KalibrImu, ReadsNoiseRateAndExtrinsics) {
  const ImuCalibration imu = ReadKalibrImu(WriteTestFile("imu.yaml", kImu));
  EXPECT_EQ(imu.name, "imu0");
  EXPECT_DOUBLE_EQ(imu.noise.accel_noise_density, 0.002);
  EXPECT_DOUBLE_EQ(imu.noise.accel_random_walk, 0.003);
  EXPECT_DOUBLE_EQ(imu.noise.gyro_noise_density, 0.00016968);
  EXPECT_DOUBLE_EQ(imu.noise.gyro_random_walk, 1.9393e-05);
  EXPECT_DOUBLE_EQ(imu.rate_hz, 200.0);
  EXPECT_THAT(imu.T_body_imu.translation(), MatrixNear(Eigen::Vector3d(-0.5, 0, 0), 0.0));
  // Kalibr's input imu.yaml has the same keys at top level and no T_i_b.
  const ImuCalibration flat = ReadKalibrImu(
      WriteTestFile("flat.yaml",
                    "rostopic: /imu0\nupdate_rate: 100\naccelerometer_noise_density: 0.01\n"
                    "accelerometer_random_walk: 0.0002\ngyroscope_noise_density: 0.005\n"
                    "gyroscope_random_walk: 4.0e-06\n"));
  EXPECT_DOUBLE_EQ(flat.rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(flat.noise.gyro_random_walk, 4.0e-06);
  EXPECT_THAT(flat.T_body_imu, PoseNear(SE3d(), 0.0));
}

TEST(KalibrImu, RoundTripAndErrors) {
  Rng rng(/*seed=*/8);
  ImuCalibration imu;
  imu.T_body_imu = RandomPose(rng, 0.1);
  imu.rate_hz = 400;
  imu.noise.gyro_noise_density = 1.234e-4;
  const auto path = TestTempDir() / "imu.yaml";
  WriteKalibrImu(path, imu);
  const ImuCalibration read = ReadKalibrImu(path);
  EXPECT_THAT(read.T_body_imu.matrix(), MatrixNear(imu.T_body_imu.matrix(), 1e-9));
  EXPECT_EQ(read.rate_hz, 400);
  EXPECT_EQ(read.noise.gyro_noise_density, 1.234e-4);
  EXPECT_EQ(read.noise.accel_random_walk, imu.noise.accel_random_walk);

  EXPECT_THAT(
      [] { ReadKalibrImu(WriteTestFile("a.yaml", Replace(kImu, "  update_rate: 200.0\n", ""))); },
      ThrowsMessage<InputError>(HasSubstr("a.yaml:1: imu0: missing key 'update_rate'")));
  EXPECT_THAT(
      [] { ReadKalibrImu(WriteTestFile("b.yaml", Replace(kImu, "0.003", "-0.003"))); },
      ThrowsMessage<InputError>(HasSubstr("b.yaml:8: imu0.accelerometer_random_walk must be > 0")));
  EXPECT_THAT(
      [] {
        ReadKalibrImu(WriteTestFile("c.yaml", Replace(kImu, "[0, 1, 0, 0]", "[0, 1, 0.5, 0]")));
      },
      ThrowsMessage<InputError>(HasSubstr("c.yaml:3: imu0.T_i_b: not a rotation matrix")));
  EXPECT_THAT([] { ReadKalibrImu(WriteTestFile("d.yaml", Replace(kImu, "0.002", ".nan"))); },
              ThrowsMessage<InputError>(HasSubstr("d.yaml:7")));
}

TEST(KalibrRig, CombinesCamchainAndImu) {
  const RigCalibration rig =
      ReadKalibrRig(WriteTestFile("camchain.yaml", kCamchain), WriteTestFile("imu.yaml", kImu));
  EXPECT_EQ(rig.cameras.size(), 2u);
  EXPECT_DOUBLE_EQ(rig.imu.rate_hz, 200.0);
}

}  // namespace
}  // namespace mavis::io
