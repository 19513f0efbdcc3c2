#include "mavis/io/euroc_writer.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "euroc_test_data.h"
#include "mavis/base/rng.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/io/euroc_csv.h"
#include "mavis/io/euroc_dataset.h"
#include "test_support.h"

namespace mavis::io {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::MatrixNear;
using ::mavis::testing::PoseNear;
using ::mavis::testing::RandomPose;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::TestTempDir;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

CameraCalibration MakeCamera(const std::string& name, const std::string& distortion, Rng& rng) {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = distortion;
  p.intrinsics = {rng.Uniform(300, 500), rng.Uniform(300, 500), 15.3, 11.7};
  p.distortion = {rng.Uniform(-0.3, 0.3), rng.Uniform(-0.1, 0.1), rng.Uniform(-1e-3, 1e-3),
                  rng.Uniform(-1e-3, 1e-3)};
  p.width = 32;
  p.height = 24;
  return {.name = name,
          .camera = CreateCamera(p),
          .T_body_cam = RandomPose(rng, 0.2),
          .rate_hz = 20.0,
          .time_offset_s = 0.0};
}

TEST(EurocWriter, RoundTripsEveryStream) {
  Rng rng(/*seed=*/11);
  const fs::path root = TestTempDir() / "roundtrip";
  fs::remove_all(root);
  const CameraCalibration cam0 = MakeCamera("cam0", "radtan", rng);
  const CameraCalibration cam1 = MakeCamera("cam1", "equidistant", rng);
  const ImuCalibration imu{.name = "imu0",
                           .T_body_imu = RandomPose(rng, 0.1),
                           .rate_hz = 200.0,
                           .noise = {.gyro_noise_density = 1.1e-4,
                                     .gyro_random_walk = 2.2e-5,
                                     .accel_noise_density = 3.3e-3,
                                     .accel_random_walk = 4.4e-4}};
  std::vector<ImageFrame> frames;
  std::vector<ImuSample> imu_samples;
  std::vector<GroundTruthSample> gt;
  std::vector<PositionSample> positions;
  {
    EurocWriter writer(root);
    writer.AddCamera(cam0, 0);
    writer.AddCamera(cam1, 1);
    writer.AddImu(imu);
    writer.AddGroundTruth("state_groundtruth_estimate0", RandomPose(rng, 0.1), 200.0);
    writer.AddPositionSensor("leica0", RandomPose(rng, 0.1), 20.0);
    for (int k = 0; k < 40; ++k) {
      const Timestamp t = testing::kT0 + k * testing::kImuPeriodNs + 123;
      imu_samples.push_back({t, rng.Gaussian3(), rng.Gaussian3() * 10.0});
      EXPECT_TRUE(writer.Write(imu_samples.back()));
      gt.push_back({.t_ns = t + 7,
                    .T_world_body = RandomPose(rng),
                    .v_world_body = rng.Gaussian3(),
                    .gyro_bias = rng.Gaussian3() * 1e-3,
                    .accel_bias = rng.Gaussian3() * 1e-2});
      EXPECT_TRUE(writer.Write(gt.back()));
      if (k % 10 == 0) {
        for (int c = 0; c < 2; ++c) {
          cv::Mat image(24, 32, c == 0 ? CV_8UC1 : CV_16UC1);
          cv::randu(image, 0, c == 0 ? 255 : 65535);
          frames.push_back({t, c, image});
          EXPECT_TRUE(writer.Write(frames.back()));
        }
        positions.push_back({t + 1, rng.Gaussian3()});
        writer.WritePosition("leica0", positions.back());
      }
    }
    EXPECT_FALSE(writer.Write(RangeSample{.t_ns = 5, .range_m = 1.0, .valid = true}));
    writer.Close();
  }
  EXPECT_TRUE(fs::exists(root / "mav0/cam0/sensor.yaml"));

  const EurocDataset d = ReadEurocDataset(root);
  EXPECT_TRUE(d.warnings.empty());
  ASSERT_EQ(d.cameras.size(), 2u);
  const std::vector<CameraCalibration> written = {cam0, cam1};
  for (int c = 0; c < 2; ++c) {
    const EurocCameraStream& cam = d.cameras[c];
    EXPECT_EQ(cam.name, written[c].name);
    ASSERT_NE(cam.calibration.camera, nullptr);
    EXPECT_EQ(cam.calibration.camera->model_name(), written[c].camera->model_name());
    EXPECT_EQ(cam.calibration.camera->parameters().intrinsics,
              written[c].camera->parameters().intrinsics);
    EXPECT_EQ(cam.calibration.camera->parameters().distortion,
              written[c].camera->parameters().distortion);
    EXPECT_EQ(cam.calibration.camera->width(), 32);
    EXPECT_THAT(cam.calibration.T_body_cam, PoseNear(written[c].T_body_cam, 1e-14));
    EXPECT_DOUBLE_EQ(cam.calibration.rate_hz, 20.0);
    ASSERT_EQ(cam.frames.size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) {
      const ImageFrame& expected = frames[2 * k + c];
      EXPECT_EQ(cam.frames[k].t_ns, expected.t_ns);
      const cv::Mat image = cam.LoadImage(k, ImageReadMode::kUnchanged);
      ASSERT_EQ(image.type(), expected.image.type());
      EXPECT_EQ(cv::norm(image, expected.image, cv::NORM_INF), 0.0);  // PNG is lossless
    }
  }
  ASSERT_EQ(d.imus.size(), 1u);
  EXPECT_THAT(d.imus[0].calibration.T_body_imu, PoseNear(imu.T_body_imu, 1e-14));
  EXPECT_EQ(d.imus[0].calibration.noise.gyro_noise_density, 1.1e-4);
  EXPECT_EQ(d.imus[0].calibration.noise.accel_random_walk, 4.4e-4);
  ASSERT_EQ(d.imus[0].samples.size(), imu_samples.size());
  for (std::size_t i = 0; i < imu_samples.size(); ++i) {
    EXPECT_EQ(d.imus[0].samples[i].t_ns, imu_samples[i].t_ns);
    EXPECT_EQ(d.imus[0].samples[i].omega_body, imu_samples[i].omega_body);  // bit exact
    EXPECT_EQ(d.imus[0].samples[i].accel_body, imu_samples[i].accel_body);
  }
  ASSERT_EQ(d.ground_truths.size(), 1u);
  EXPECT_DOUBLE_EQ(d.ground_truths[0].rate_hz, 200.0);
  ASSERT_EQ(d.ground_truths[0].samples.size(), gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const GroundTruthSample& s = d.ground_truths[0].samples[i];
    EXPECT_EQ(s.t_ns, gt[i].t_ns);
    EXPECT_THAT(s.T_world_body, PoseNear(gt[i].T_world_body, 1e-14));
    EXPECT_EQ(s.v_world_body, gt[i].v_world_body);
    EXPECT_EQ(s.gyro_bias, gt[i].gyro_bias);
    EXPECT_EQ(s.accel_bias, gt[i].accel_bias);
  }
  ASSERT_EQ(d.positions.size(), 1u);
  ASSERT_EQ(d.positions[0].samples.size(), positions.size());
  EXPECT_EQ(d.positions[0].samples[3].p_world_sensor, positions[3].p_world_sensor);
}

TEST(EurocWriter, CopiesTheSharedSampleCalibrationExactly) {
  const fs::path sample = SharedDataDir() / "euroc_v1_01_micro";
  if (!fs::exists(sample / "mav0")) GTEST_SKIP() << "no EuRoC sample at " << sample;
  EurocDataset d = ReadEurocDataset(sample);
  for (auto& cam : d.cameras) cam.frames.resize(2);  // two images each keep the test fast
  for (auto& cam : d.cameras) cam.csv_lines.resize(2);
  const fs::path root = TestTempDir() / "copy";
  fs::remove_all(root);
  WriteEurocDataset(root, d);
  const EurocDataset copy = ReadEurocDataset(root);
  ASSERT_EQ(copy.cameras.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(copy.cameras[c].calibration.camera->parameters().intrinsics,
              d.cameras[c].calibration.camera->parameters().intrinsics);
    EXPECT_EQ(copy.cameras[c].calibration.camera->parameters().distortion,
              d.cameras[c].calibration.camera->parameters().distortion);
    EXPECT_THAT(copy.cameras[c].calibration.T_body_cam.matrix(),
                MatrixNear(d.cameras[c].calibration.T_body_cam.matrix(), 1e-15));
    const cv::Mat a = copy.cameras[c].LoadImage(1);
    const cv::Mat b = d.cameras[c].LoadImage(1);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(copy.imus[0].samples.size(), 29120u);
  EXPECT_EQ(copy.imus[0].samples[1234].omega_body, d.imus[0].samples[1234].omega_body);
  EXPECT_TRUE(copy.ground_truths[0].samples.empty());
}

TEST(EurocWriter, RefusesToOverwriteUnlessAsked) {
  const fs::path root = TestTempDir() / "overwrite";
  fs::remove_all(root);
  const ImuCalibration imu;
  {
    EurocWriter writer(root);
    writer.AddImu(imu);
  }
  EurocWriter again(root);
  EXPECT_THAT([&] { again.AddImu(imu); },
              ThrowsMessage<InputError>(HasSubstr("imu0/data.csv: already exists")));
  EurocWriter forced(root, {.overwrite = true});
  EXPECT_NO_THROW(forced.AddImu(imu));
}

TEST(EurocWriter, UnorderedStampsAreABug) {
  const fs::path root = TestTempDir() / "unordered";
  fs::remove_all(root);
  EurocWriter writer(root);
  writer.AddImu(ImuCalibration{});
  writer.Write(ImuSample{.t_ns = 10});
  EXPECT_THROW(writer.Write(ImuSample{.t_ns = 10}), std::logic_error);
}

}  // namespace
}  // namespace mavis::io
