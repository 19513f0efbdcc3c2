// Features tracked from cam0 to cam1 of EuRoC V1_01 satisfy the epipolar constraint given by the
// two sensor.yaml extrinsics: a joint check of the yaml reader (T_BS, intrinsics, distortion),
// the radtan model's unprojection and the frame conventions.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "mavis/io/euroc_dataset.h"
#include "test_support.h"

namespace mavis {
namespace {

// Distance in pixels of x0 (camera 0, z = 1 plane) from the epipolar line of x1, scaled by f0.
double EpipolarErrorPx(const Eigen::Matrix3d& E, const Eigen::Vector3d& x0,
                       const Eigen::Vector3d& x1, double f0) {
  const Eigen::Vector3d line = E * x1;
  return f0 * std::abs(x0.dot(line)) / line.head<2>().norm();
}

TEST(EurocStereo, TrackedFeaturesSatisfyEpipolarConstraint) {
  const auto dir = testing::SharedDataDir() / "euroc_v1_01_micro";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no EuRoC sample at " << dir;
  const io::EurocDataset dataset = io::ReadEurocDataset(dir);
  const io::EurocCameraStream* cam0 = dataset.FindCamera("cam0");
  const io::EurocCameraStream* cam1 = dataset.FindCamera("cam1");
  ASSERT_NE(cam0, nullptr);
  ASSERT_NE(cam1, nullptr);

  const SE3d T_cam0_cam1 = cam0->calibration.T_body_cam.inverse() * cam1->calibration.T_body_cam;
  // The VI-sensor baseline is about 11 cm along x.
  EXPECT_NEAR(T_cam0_cam1.translation().norm(), 0.110, 0.005);
  const Eigen::Matrix3d E = SO3d::Hat(T_cam0_cam1.translation()) * T_cam0_cam1.rotation().matrix();
  const double f0 = cam0->calibration.camera->parameters().intrinsics[0];

  std::vector<double> errors_px;
  for (std::size_t i = 0; i < cam0->frames.size(); i += 10) {
    const cv::Mat left = cam0->LoadImage(i);
    const cv::Mat right = cam1->LoadImage(i);
    ASSERT_EQ(cam0->frames[i].t_ns, cam1->frames[i].t_ns);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(left, corners, 300, 0.01, 12.0);
    std::vector<cv::Point2f> tracked;
    std::vector<cv::Point2f> back;
    std::vector<unsigned char> ok_fwd;
    std::vector<unsigned char> ok_bwd;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(left, right, corners, tracked, ok_fwd, err, cv::Size(21, 21), 4);
    cv::calcOpticalFlowPyrLK(right, left, tracked, back, ok_bwd, err, cv::Size(21, 21), 4);
    for (std::size_t k = 0; k < corners.size(); ++k) {
      if (!ok_fwd[k] || !ok_bwd[k]) continue;
      if (cv::norm(back[k] - corners[k]) > 0.3) continue;  // forward-backward consistency
      Eigen::Vector3d x0;
      Eigen::Vector3d x1;
      if (!cam0->calibration.camera->Unproject({corners[k].x, corners[k].y}, &x0)) continue;
      if (!cam1->calibration.camera->Unproject({tracked[k].x, tracked[k].y}, &x1)) continue;
      errors_px.push_back(EpipolarErrorPx(E, x0, x1, f0));
    }
  }
  ASSERT_GT(errors_px.size(), 500u);
  std::nth_element(errors_px.begin(), errors_px.begin() + errors_px.size() / 2, errors_px.end());
  const double median_px = errors_px[errors_px.size() / 2];
  RecordProperty("median_epipolar_error_px", std::to_string(median_px));
  RecordProperty("num_matches", static_cast<int>(errors_px.size()));
  EXPECT_LT(median_px, 0.5);
  // A wrong extrinsic convention (T_BS inverted) or a dropped distortion is far above this.
}

TEST(EurocStereo, InvertedExtrinsicsAreDetected) {
  // The same check must fail for a wrong convention, or it proves nothing.
  const auto dir = testing::SharedDataDir() / "euroc_v1_01_micro";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no EuRoC sample at " << dir;
  const io::EurocDataset dataset = io::ReadEurocDataset(dir);
  const io::EurocCameraStream& cam0 = dataset.cameras[0];
  const io::EurocCameraStream& cam1 = dataset.cameras[1];
  const SE3d T_wrong = cam0.calibration.T_body_cam * cam1.calibration.T_body_cam.inverse();
  const Eigen::Matrix3d E = SO3d::Hat(T_wrong.translation()) * T_wrong.rotation().matrix();
  const cv::Mat left = cam0.LoadImage(0);
  const cv::Mat right = cam1.LoadImage(0);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(left, corners, 200, 0.01, 12.0);
  std::vector<cv::Point2f> tracked;
  std::vector<unsigned char> ok;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(left, right, corners, tracked, ok, err, cv::Size(21, 21), 4);
  std::vector<double> errors_px;
  for (std::size_t k = 0; k < corners.size(); ++k) {
    Eigen::Vector3d x0;
    Eigen::Vector3d x1;
    if (!ok[k] || !cam0.calibration.camera->Unproject({corners[k].x, corners[k].y}, &x0) ||
        !cam1.calibration.camera->Unproject({tracked[k].x, tracked[k].y}, &x1)) {
      continue;
    }
    errors_px.push_back(EpipolarErrorPx(E, x0, x1, 458.654));
  }
  ASSERT_GT(errors_px.size(), 50u);
  std::nth_element(errors_px.begin(), errors_px.begin() + errors_px.size() / 2, errors_px.end());
  EXPECT_GT(errors_px[errors_px.size() / 2], 2.0);
}

}  // namespace
}  // namespace mavis
