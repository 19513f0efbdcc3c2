// Stereo rectification: row alignment of synthetic matches, agreement with cv::stereoRectify and,
// when the shared EuRoC clip is present, row alignment of tracked corners in real images.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/cameras/stereo_rectification.h"
#include "test_cameras.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::EurocCam0;
using ::mavis::testing::EurocCam1;
using ::mavis::testing::MatrixNear;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::TumViCam0;
using ::mavis::testing::TumViCam1;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// The EuRoC VI-sensor extrinsics (cam0/cam1 sensor.yaml T_BS), body = IMU frame.
SE3d EurocT_body_cam0() {
  Eigen::Matrix4d T;
  T << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975, 0.999557249008,
      0.0149672133247, 0.025715529948, -0.064676986768, -0.0257744366974, 0.00375618835797,
      0.999660727178, 0.00981073058949, 0.0, 0.0, 0.0, 1.0;
  return SE3d::FromMatrix(T);
}

SE3d EurocT_body_cam1() {
  Eigen::Matrix4d T;
  T << 0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556, 0.999598781151,
      0.0130119051815, 0.0251588363115, 0.0453689425024, -0.0253898008918, 0.0179005838253,
      0.999517347078, 0.00786212447038, 0.0, 0.0, 0.0, 1.0;
  return SE3d::FromMatrix(T);
}

SE3d EurocT_cam0_cam1() { return EurocT_body_cam0().inverse() * EurocT_body_cam1(); }

cv::Mat ToCv(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  }
  return out;
}

Eigen::Matrix3d FromCv(const cv::Mat& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  }
  return out;
}

// Projects points seen by both cameras, undistorts them into the rectified pair and checks
// that rows agree and that disparity gives depth.
void ExpectRowsAligned(const CameraModel& cam0, const CameraModel& cam1, const SE3d& T_cam0_cam1,
                       const StereoRectification& rect) {
  Rng rng(31);
  const SE3d T_cam1_cam0 = T_cam0_cam1.inverse();
  const Eigen::Matrix3d K = rect.camera.K();
  int num_checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p_cam0(rng.Uniform(-3.0, 3.0), rng.Uniform(-2.0, 2.0),
                                 rng.Uniform(0.5, 8.0));
    Eigen::Vector2d uv0;
    Eigen::Vector2d uv1;
    if (!cam0.Project(p_cam0, &uv0) || !cam1.Project(T_cam1_cam0 * p_cam0, &uv1) ||
        !cam0.InImage(uv0) || !cam1.InImage(uv1)) {
      continue;
    }
    Eigen::Vector2d r0;
    Eigen::Vector2d r1;
    ASSERT_TRUE(UndistortPoint(cam0, uv0, K, rect.R_rect0_cam0, &r0));
    ASSERT_TRUE(UndistortPoint(cam1, uv1, K, rect.R_rect1_cam1, &r1));
    EXPECT_NEAR(r0.y(), r1.y(), 1e-6);
    const double z_rect0 = (rect.R_rect0_cam0 * p_cam0).z();
    EXPECT_NEAR(rect.DepthFromDisparity(r0.x() - r1.x()), z_rect0, 1e-6 * z_rect0 * z_rect0);
    ++num_checked;
  }
  EXPECT_GT(num_checked, 200);
}

TEST(StereoRectification, AlignsRowsOfTheEurocRig) {
  const PinholeRadtanCamera cam0 = EurocCam0();
  const PinholeRadtanCamera cam1 = EurocCam1();
  const SE3d T_cam0_cam1 = EurocT_cam0_cam1();
  const StereoRectification rect = ComputeStereoRectification(cam0, cam1, T_cam0_cam1);
  EXPECT_NEAR(rect.baseline_m, 0.1101, 1e-3);  // the VI-sensor's 11 cm
  // Both rectified frames are parallel and the baseline lies on their x axis.
  EXPECT_THAT(rect.R_rect0_cam0.matrix(),
              MatrixNear((rect.R_rect1_cam1 * T_cam0_cam1.rotation().inverse()).matrix(), 1e-12));
  EXPECT_THAT((rect.R_rect0_cam0 * T_cam0_cam1.translation()).eval(),
              MatrixNear(Eigen::Vector3d(rect.baseline_m, 0, 0), 1e-12));
  ExpectRowsAligned(cam0, cam1, T_cam0_cam1, rect);
  // At balance 0 every rectified pixel of both images has a source pixel.
  const StereoRectificationMaps maps = ComputeStereoRectificationMaps(cam0, cam1, rect);
  EXPECT_EQ(maps.cam0.valid_fraction, 1.0);
  EXPECT_EQ(maps.cam1.valid_fraction, 1.0);
}

TEST(StereoRectification, RotationsMatchOpenCvStereoRectify) {
  const PinholeRadtanCamera cam0 = EurocCam0();
  const PinholeRadtanCamera cam1 = EurocCam1();
  for (const SE3d& T_cam0_cam1 :
       {EurocT_cam0_cam1(),
        SE3d(SO3d::Exp(Eigen::Vector3d(0.05, -0.08, 0.03)), Eigen::Vector3d(0.2, 0.01, -0.03)),
        SE3d(SO3d::Exp(Eigen::Vector3d(-0.02, 0.04, -0.06)), Eigen::Vector3d(-0.3, 0.02, 0.01))}) {
    const StereoRectification rect = ComputeStereoRectification(cam0, cam1, T_cam0_cam1);
    // OpenCV's R, T take camera-1 points to camera 2: R_cam1_cam0, t_cam1_cam0.
    const SE3d T_cam1_cam0 = T_cam0_cam1.inverse();
    cv::Mat R1, R2, P1, P2, Q;
    const cv::Vec3d t(T_cam1_cam0.translation().data());
    cv::stereoRectify(ToCv(cam0.K()), cv::Vec4d(cam0.distortion().data()), ToCv(cam1.K()),
                      cv::Vec4d(cam1.distortion().data()), cv::Size(752, 480),
                      ToCv(T_cam1_cam0.rotation().matrix()), t, R1, R2, P1, P2, Q);
    EXPECT_THAT(rect.R_rect0_cam0.matrix(), MatrixNear(FromCv(R1), 1e-12));
    EXPECT_THAT(rect.R_rect1_cam1.matrix(), MatrixNear(FromCv(R2), 1e-12));
    // P2's Tx = -fu * baseline in OpenCV's convention; the sign says which side cam1 is on.
    EXPECT_NEAR(P2.at<double>(0, 3) / P2.at<double>(0, 0), -rect.baseline_m, 1e-12);
    ExpectRowsAligned(cam0, cam1, T_cam0_cam1, rect);
  }
}

TEST(StereoRectification, AlignsRowsOfAFisheyeRig) {
  const PinholeEquiCamera cam0 = TumViCam0();
  const PinholeEquiCamera cam1 = TumViCam1();
  const SE3d T_cam0_cam1(SO3d::Exp(Eigen::Vector3d(0.01, 0.03, -0.005)),
                         Eigen::Vector3d(0.101, -0.002, 0.004));
  PinholeFitOptions options;
  options.balance = 0.5;
  const StereoRectification rect = ComputeStereoRectification(cam0, cam1, T_cam0_cam1, options);
  ExpectRowsAligned(cam0, cam1, T_cam0_cam1, rect);
  EXPECT_EQ(rect.camera.width(), 512);
}

TEST(StereoRectification, RejectsCoincidentCentres) {
  EXPECT_THAT(
      [] {
        ComputeStereoRectification(EurocCam0(), EurocCam1(),
                                   SE3d(SO3d::RotZ(0.1), Eigen::Vector3d::Zero()));
      },
      ThrowsMessage<InvalidOptions>(HasSubstr("stereo rectification needs distinct camera")));
}

// Real EuRoC images: corners tracked from the rectified left image into the rectified right
// image stay on their row.
TEST(StereoRectification, AlignsRowsOfRealEurocImages) {
  const auto dir = SharedDataDir() / "euroc_v1_01_micro" / "mav0";
  const auto left = dir / "cam0" / "data" / "1403715273262142976.png";
  const auto right = dir / "cam1" / "data" / "1403715273262142976.png";
  if (!std::filesystem::exists(left) || !std::filesystem::exists(right)) {
    GTEST_SKIP() << "no EuRoC stereo pair at " << left << " and " << right;
  }
  const cv::Mat image0 = cv::imread(left.string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat image1 = cv::imread(right.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image0.empty());
  ASSERT_FALSE(image1.empty());
  const PinholeRadtanCamera cam0 = EurocCam0();
  const PinholeRadtanCamera cam1 = EurocCam1();
  const StereoRectification rect = ComputeStereoRectification(cam0, cam1, EurocT_cam0_cam1());
  const StereoRectificationMaps maps = ComputeStereoRectificationMaps(cam0, cam1, rect);
  cv::Mat rect0;
  cv::Mat rect1;
  cv::remap(image0, rect0, maps.cam0.map_x, maps.cam0.map_y, cv::INTER_LINEAR);
  cv::remap(image1, rect1, maps.cam1.map_x, maps.cam1.map_y, cv::INTER_LINEAR);

  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(rect0, corners, 300, 0.01, 10.0);
  ASSERT_GT(corners.size(), 100u);
  std::vector<cv::Point2f> tracked;
  std::vector<unsigned char> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(rect0, rect1, corners, tracked, status, error, cv::Size(21, 21), 3);
  std::vector<double> dv;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const double disparity = corners[i].x - tracked[i].x;
    if (status[i] && disparity > 0.0 && disparity < 120.0) {
      dv.push_back(std::abs(corners[i].y - tracked[i].y));
    }
  }
  ASSERT_GT(dv.size(), 80u);
  std::sort(dv.begin(), dv.end());
  const double median_dv = dv[dv.size() / 2];
  RecordProperty("median_row_error_px", fmt::format("{:.3g}", median_dv));
  EXPECT_LT(median_dv, 0.4);  // measured 0.22 px; unrectified images are off by pixels
  EXPECT_LT(dv[dv.size() * 8 / 10], 1.0);
}

}  // namespace
}  // namespace mavis
