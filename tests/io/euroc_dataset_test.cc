#include "mavis/io/euroc_dataset.h"

#include <filesystem>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "euroc_test_data.h"
#include "mavis/base/errors.h"
#include "test_support.h"

namespace mavis::io {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::MatrixNear;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::TestTempDir;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

fs::path MicroSample() { return SharedDataDir() / "euroc_v1_01_micro"; }

TEST(EurocDataset, ReadsEveryStreamOfTheSharedSample) {
  if (!fs::exists(MicroSample() / "mav0")) GTEST_SKIP() << "no EuRoC sample at " << MicroSample();
  const EurocDataset d = ReadEurocDataset(MicroSample());
  EXPECT_EQ(d.StreamNames(),
            (std::vector<std::string>{"cam0", "cam1", "imu0", "state_groundtruth_estimate0"}));
  ASSERT_EQ(d.cameras.size(), 2u);
  const EurocCameraStream& cam0 = d.cameras[0];
  const EurocCameraStream& cam1 = d.cameras[1];
  EXPECT_EQ(cam0.camera_index, 0);
  EXPECT_EQ(cam1.camera_index, 1);
  EXPECT_EQ(cam0.frames.size(), 95u);
  EXPECT_EQ(cam1.frames.size(), 95u);  // data.csv lists 99: 4 trailing images are absent
  EXPECT_EQ(cam0.frames.front().t_ns, 1403715273262142976);
  EXPECT_EQ(cam0.frames.back().t_ns, 1403715277962142976);
  EXPECT_EQ(cam1.frames.back().t_ns, 1403715277962142976);
  EXPECT_EQ(cam0.csv_lines.front(), 2);

  ASSERT_EQ(d.imus.size(), 1u);
  const EurocImuStream& imu = d.imus[0];
  ASSERT_EQ(imu.samples.size(), 29120u);
  // First row: 1403715273262142976,-0.0020943951023931952,0.017453292519943295,
  // 0.07749261878854824,9.0874956666666655,0.13075533333333333,-3.6938381666666662
  EXPECT_EQ(imu.samples[0].t_ns, 1403715273262142976);
  EXPECT_DOUBLE_EQ(imu.samples[0].omega_body.x(), -0.0020943951023931952);
  EXPECT_DOUBLE_EQ(imu.samples[0].accel_body.z(), -3.6938381666666662);
  EXPECT_EQ(imu.samples.back().t_ns, 1403715418857143040);
  EXPECT_DOUBLE_EQ(imu.calibration.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(imu.calibration.noise.gyro_noise_density, 1.6968e-04);
  EXPECT_DOUBLE_EQ(imu.calibration.noise.gyro_random_walk, 1.9393e-05);
  EXPECT_DOUBLE_EQ(imu.calibration.noise.accel_noise_density, 2.0e-3);
  EXPECT_DOUBLE_EQ(imu.calibration.noise.accel_random_walk, 3.0e-3);
  EXPECT_THAT(imu.calibration.T_body_imu.matrix(), MatrixNear(Eigen::Matrix4d::Identity(), 0.0));

  // cam0 sensor.yaml: intrinsics, distortion, T_BS.
  ASSERT_NE(cam0.calibration.camera, nullptr);
  EXPECT_EQ(cam0.calibration.camera->model_name(), "pinhole-radtan");
  EXPECT_EQ(cam0.calibration.camera->width(), 752);
  EXPECT_EQ(cam0.calibration.camera->height(), 480);
  EXPECT_DOUBLE_EQ(cam0.calibration.rate_hz, 20.0);
  EXPECT_EQ(cam0.calibration.camera->parameters().intrinsics,
            (std::vector<double>{458.654, 457.296, 367.215, 248.375}));
  Eigen::Matrix4d T_BS;
  T_BS << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,  //
      0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,          //
      -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,      //
      0.0, 0.0, 0.0, 1.0;
  EXPECT_THAT(cam0.calibration.T_body_cam.matrix(), MatrixNear(T_BS, 1e-9));
  // The stereo baseline: cam1 sits ~11 cm from cam0 along cam0's x axis.
  const SE3d T_cam0_cam1 = cam0.calibration.T_body_cam.inverse() * cam1.calibration.T_body_cam;
  EXPECT_NEAR(T_cam0_cam1.translation().norm(), 0.110, 0.001);
  EXPECT_GT(T_cam0_cam1.translation().x(), 0.10);

  // Ground truth: sensor.yaml only, so an empty stream and a warning.
  ASSERT_EQ(d.ground_truths.size(), 1u);
  EXPECT_TRUE(d.ground_truths[0].samples.empty());

  // The 4 dropped cam1 rows (lines 97..100) and the empty ground truth are the warnings.
  int dropped = 0;
  for (const DatasetIssue& w : d.warnings) {
    EXPECT_EQ(w.severity, IssueSeverity::kWarning);
    if (w.message.find("row dropped") != std::string::npos) {
      ++dropped;
      EXPECT_EQ(w.path.filename(), "data.csv");
      EXPECT_GE(w.line, 97);
    }
  }
  EXPECT_EQ(dropped, 4);
  EXPECT_EQ(d.warnings.size(), 5u);

  const RigCalibration rig = d.Rig();
  EXPECT_EQ(rig.cameras.size(), 2u);
  EXPECT_EQ(rig.imu.name, "imu0");
}

TEST(EurocDataset, OpensTheMav0FolderItself) {
  if (!fs::exists(MicroSample() / "mav0")) GTEST_SKIP() << "no EuRoC sample at " << MicroSample();
  const EurocDataset d = ReadEurocDataset(MicroSample() / "mav0",
                                          {.skip_sensors = {"imu0"}, .drop_missing_images = true});
  EXPECT_EQ(d.mav0_dir, MicroSample() / "mav0");
  EXPECT_TRUE(d.imus.empty());
  EXPECT_EQ(d.cameras.size(), 2u);
}

TEST(EurocDataset, LoadsImagesLazily) {
  if (!fs::exists(MicroSample() / "mav0")) GTEST_SKIP() << "no EuRoC sample at " << MicroSample();
  const EurocDataset d = ReadEurocDataset(MicroSample(), {.skip_sensors = {"imu0"}});
  const ImageFrame frame = d.cameras[1].LoadFrame(94);
  EXPECT_EQ(frame.t_ns, 1403715277962142976);
  EXPECT_EQ(frame.camera_index, 1);
  EXPECT_EQ(frame.image.type(), CV_8UC1);
  EXPECT_EQ(frame.image.cols, 752);
  EXPECT_EQ(frame.image.rows, 480);
  EXPECT_GT(cv::mean(frame.image)[0], 10.0);  // a real picture, not black
}

TEST(EurocDataset, ReadsASyntheticDataset) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "small");
  const EurocDataset d = ReadEurocDataset(dir);
  EXPECT_TRUE(d.warnings.empty());
  ASSERT_EQ(d.cameras.size(), 2u);
  EXPECT_EQ(d.cameras[0].frames.size(), 10u);
  EXPECT_EQ(d.imus[0].samples.size(), 100u);
  ASSERT_EQ(d.ground_truths[0].samples.size(), 50u);
  EXPECT_NEAR(d.ground_truths[0].samples[7].T_world_body.translation().x(), 0.07, 1e-15);
  const cv::Mat image = d.cameras[1].LoadImage(3);
  EXPECT_EQ(image.at<std::uint8_t>(5, 5), 13);
}

TEST(EurocDataset, DropsRowsWhoseImageIsMissingOrFailsWhenAsked) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "missing");
  const fs::path image =
      dir / "mav0/cam0/data" / fmt::format("{}.png", testing::kT0 + 2 * testing::kCameraPeriodNs);
  fs::remove(image);
  const EurocDataset d = ReadEurocDataset(dir);
  EXPECT_EQ(d.cameras[0].frames.size(), 9u);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0].ToString(), HasSubstr("cam0/data.csv:4: image data/"));
  EXPECT_THAT([&] { ReadEurocDataset(dir, {.drop_missing_images = false}); },
              ThrowsMessage<InputError>(HasSubstr("cam0/data.csv:4: image data/")));
}

TEST(EurocDataset, ImageMissingOrCorruptAtLoadNamesTheFile) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "corrupt");
  const EurocDataset d = ReadEurocDataset(dir);
  const fs::path image = d.cameras[0].frames[4].image_path;
  testing::WriteText(image, "not a png at all");
  EXPECT_THAT([&] { d.cameras[0].LoadImage(4); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("cam0/data.csv:6: image"),
                                              HasSubstr(image.filename().string()),
                                              HasSubstr("cannot be decoded"))));
  fs::remove(d.cameras[0].frames[5].image_path);
  EXPECT_THAT([&] { d.cameras[0].LoadImage(5); },
              ThrowsMessage<InputError>(HasSubstr("is missing or cannot be decoded")));
}

TEST(EurocDataset, BadInputAnywhereIsOneErrorNamingFileAndLine) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "badimu");
  std::string imu = testing::ImuCsvText(20);
  imu.insert(imu.find('\n', imu.find('\n') + 1) + 1, "garbage line\n");  // becomes line 3
  testing::WriteText(dir / "mav0/imu0/data.csv", imu);
  EXPECT_THAT([&] { ReadEurocDataset(dir); },
              ThrowsMessage<InputError>(HasSubstr("imu0/data.csv:3: expected 7 fields, got 1")));

  const fs::path dir2 = testing::WriteSmallEuroc(TestTempDir() / "badcam");
  testing::WriteText(dir2 / "mav0/cam1/sensor.yaml", testing::CameraYamlText("omni"));
  EXPECT_THAT([&] { ReadEurocDataset(dir2); },
              ThrowsMessage<InputError>(HasSubstr("cam1/sensor.yaml:18: cannot make a camera")));
}

TEST(EurocDataset, RejectsFoldersThatAreNoDataset) {
  const fs::path empty = TestTempDir() / "empty";
  fs::create_directories(empty);
  EXPECT_THAT([&] { ReadEurocDataset(empty); },
              ThrowsMessage<InputError>(HasSubstr("not an EuRoC dataset")));
  EXPECT_THAT([&] { ReadEurocDataset(TestTempDir() / "nope"); },
              ThrowsMessage<InputError>(HasSubstr("no such folder")));
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "noyaml");
  fs::remove(dir / "mav0/cam0/sensor.yaml");
  EXPECT_THAT([&] { ReadEurocDataset(dir); },
              ThrowsMessage<InputError>(HasSubstr("cam0/sensor.yaml: missing")));
}

TEST(EurocDataset, UnknownSensorFoldersAreListedNotRead) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "other");
  testing::WriteText(dir / "mav0/pointcloud0/sensor.yaml",
                     "%YAML:1.0\nsensor_type: pointcloud\nT_BS:\n  cols: 4\n  rows: 4\n  data: "
                     "[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n");
  const EurocDataset d = ReadEurocDataset(dir);
  EXPECT_EQ(d.other_sensors, std::vector<std::string>{"pointcloud0"});
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0].message, HasSubstr("'pointcloud' is not read"));
}

TEST(EurocDataset, CamerasAreInNaturalOrder) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "order", {.num_frames = 2});
  fs::copy(dir / "mav0/cam1", dir / "mav0/cam10", fs::copy_options::recursive);
  fs::copy(dir / "mav0/cam1", dir / "mav0/cam2", fs::copy_options::recursive);
  const EurocDataset d = ReadEurocDataset(dir);
  ASSERT_EQ(d.cameras.size(), 4u);
  EXPECT_EQ(d.cameras[2].name, "cam2");
  EXPECT_EQ(d.cameras[3].name, "cam10");
  EXPECT_EQ(d.cameras[3].camera_index, 10);
}

}  // namespace
}  // namespace mavis::io
