// FlowNavigator (pipelines/vo_flight.h), the onboard estimator of the ch. 3 flights, on
// synthetic inputs: a known image motion gives the known world velocity (heading -> world by the
// AHRS yaw), and bad inputs (no features, NaN sonar, zero dt, NaN IMU) are statuses, never
// exceptions or NaN estimates.

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mavis/base/rng.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/pipelines/vo_flight.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

constexpr double kG = 9.80665;
constexpr double kFocalPx = 80.0;
constexpr Timestamp kImuPeriodNs = 5'000'000;     // 200 Hz
constexpr Timestamp kFramePeriodNs = 20'000'000;  // 50 Hz
constexpr Timestamp kSonarPeriodNs = 40'000'000;  // 25 Hz

// A 160x120 pinhole looking straight down from the body origin: image x = body -y (right),
// image y = body -x (back), optical axis = body -z.
CameraCalibration DownwardCamera() {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = "none";
  p.intrinsics = {kFocalPx, kFocalPx, 79.5, 59.5};
  p.width = 160;
  p.height = 120;
  Eigen::Matrix3d R_body_cam;
  R_body_cam.col(0) = Eigen::Vector3d(0, -1, 0);
  R_body_cam.col(1) = Eigen::Vector3d(-1, 0, 0);
  R_body_cam.col(2) = Eigen::Vector3d(0, 0, -1);
  return CameraCalibration{
      .name = "cam0",
      .camera = CreateCamera(p),
      .T_body_cam = SE3d(SO3d::FromMatrix(R_body_cam), Eigen::Vector3d::Zero()),
      .rate_hz = 50.0};
}

// A blurred random texture: corners everywhere.
cv::Mat Texture(int size, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat t(size, size, CV_8UC1);
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) t.at<std::uint8_t>(r, c) = rng.UniformInt(0, 255);
  }
  cv::GaussianBlur(t, t, cv::Size(0, 0), 1.2);
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  return t;
}

struct Fed {
  std::vector<NavigatorFrame> frames;
};

// Feeds `seconds` of a vehicle at rest, level, 1 m above the floor: IMU at 200 Hz, sonar at 25
// Hz and frames at 50 Hz from make_image(k). Hooks can corrupt samples.
template <typename MakeImage>
Fed Feed(FlowNavigator& nav, double seconds, MakeImage make_image, double sonar_m = 1.0,
         bool duplicate_imu = false, bool duplicate_frames = false, bool nan_imu = false) {
  Fed feed;
  const Timestamp end = FromSeconds(seconds);
  int frame = 0;
  for (Timestamp t = kImuPeriodNs; t <= end; t += kImuPeriodNs) {
    ImuSample imu{
        .t_ns = t, .omega_body = Eigen::Vector3d::Zero(), .accel_body = Eigen::Vector3d(0, 0, kG)};
    if (nan_imu && t % (10 * kImuPeriodNs) == 0) imu.accel_body.x() = std::nan("");
    nav.AddImu(imu);
    if (duplicate_imu) nav.AddImu(imu);  // dt = 0
    if (t % kSonarPeriodNs == 0) nav.AddRange({.t_ns = t, .range_m = sonar_m, .valid = true});
    if (t % kFramePeriodNs == 0) {
      const ImageFrame f{.t_ns = t, .camera_index = 0, .image = make_image(frame++)};
      nav.AddFrame(f);
      if (duplicate_frames) nav.AddFrame(f);  // the same stamp again
    }
    for (NavigatorFrame& r : nav.Process()) feed.frames.push_back(r);
  }
  for (NavigatorFrame& r : nav.Process(true)) feed.frames.push_back(r);
  return feed;
}

void ExpectFinite(const NavigationEstimate& e) {
  EXPECT_TRUE(e.p_world.allFinite()) << e.p_world.transpose();
  EXPECT_TRUE(e.v_world.allFinite()) << e.v_world.transpose();
  EXPECT_TRUE(e.R_world_body.quaternion().coeffs().allFinite());
}

int Count(const std::map<std::string, int>& counts, const std::string& key) {
  const auto it = counts.find(key);
  return it == counts.end() ? 0 : it->second;
}

// The floor moves by one pixel per frame towards the image bottom: the body moves forward at
// 1 px * 1 m / 80 px / 0.02 s = 0.625 m/s, +x of the heading frame; with the body yawed by
// 90 degrees that is +y of the world.
class MovingFloor : public ::testing::TestWithParam<double> {};

TEST_P(MovingFloor, VelocityIsRotatedIntoTheWorld) {
  const double yaw = GetParam();
  const cv::Mat texture = Texture(400, 5);
  FlowNavigator nav(DownwardCamera());
  nav.Initialise(0, Eigen::Vector3d(0, 0, 1), SO3d::RotZ(yaw));
  const Fed feed =
      Feed(nav, 1.0, [&](int k) { return texture(cv::Rect(100, 200 - k, 160, 120)).clone(); });
  const Eigen::Vector3d expected =
      SO3d::RotZ(yaw) * Eigen::Vector3d(1.0 * 1.0 / kFocalPx / 0.02, 0, 0);
  int ok = 0;
  for (const NavigatorFrame& f : feed.frames) {
    if (f.vo_status != vo::FlowStatus::kOk) continue;
    ++ok;
    EXPECT_NEAR(f.v_world_vo.x(), expected.x(), 0.02) << "t " << ToSeconds(f.t_ns);
    EXPECT_NEAR(f.v_world_vo.y(), expected.y(), 0.02) << "t " << ToSeconds(f.t_ns);
    EXPECT_EQ(f.t_velocity_ns, f.t_ns - kFramePeriodNs / 2);  // the middle of the interval
    EXPECT_GT(f.quality, 0.3);
    EXPECT_TRUE(f.kf_status.has_value());
  }
  EXPECT_GE(ok, 45);  // all but the first frame
  ExpectFinite(nav.Estimate());
}

INSTANTIATE_TEST_SUITE_P(Yaw, MovingFloor, ::testing::Values(0.0, std::numbers::pi / 2));

TEST(FlowNavigator, StillFloorGivesZeroVelocityAndHoldsPosition) {
  const cv::Mat image = Texture(400, 7)(cv::Rect(100, 100, 160, 120)).clone();
  FlowNavigator nav(DownwardCamera());
  nav.Initialise(0, Eigen::Vector3d(0.5, -0.5, 1.0), SO3d());
  Feed(nav, 2.0, [&](int) { return image; });
  const NavigationEstimate e = nav.Estimate();
  EXPECT_GT(Count(nav.counts().velocity_updates, "accepted"), 90);
  EXPECT_FALSE(e.coasting);
  EXPECT_NEAR(e.p_world.x(), 0.5, 1e-3);
  EXPECT_NEAR(e.p_world.y(), -0.5, 1e-3);
  EXPECT_NEAR(e.p_world.z(), 1.0, 0.01);  // sonar height, floor at 0
  EXPECT_LT(e.v_world.norm(), 1e-3);
  EXPECT_EQ(e.t_ns, FromSeconds(2.0));
}

TEST(FlowNavigator, NoFeaturesCoastsWithoutNaN) {
  FlowNavigator nav(DownwardCamera());
  nav.Initialise(0, Eigen::Vector3d(0, 0, 1), SO3d());
  const cv::Mat grey(120, 160, CV_8UC1, cv::Scalar(128));
  Feed(nav, 1.0, [&](int) { return grey; });
  EXPECT_EQ(Count(nav.counts().vo_status, "low_texture"), 49);  // every frame but the first
  EXPECT_EQ(Count(nav.counts().velocity_updates, "accepted"), 0);
  const NavigationEstimate e = nav.Estimate();
  ExpectFinite(e);
  EXPECT_TRUE(e.coasting);
  EXPECT_NEAR(e.p_world.head<2>().norm(), 0.0, 1e-6);  // at rest, exact IMU: no motion
  EXPECT_GT(e.velocity_sigma_mps.x(), 0.05);           // the uncertainty grows while coasting
}

TEST(FlowNavigator, NaNSonarIsRejectedAndHeightHeld) {
  FlowNavigator nav(DownwardCamera());
  nav.Initialise(0, Eigen::Vector3d(0, 0, 1), SO3d());
  const cv::Mat grey(120, 160, CV_8UC1, cv::Scalar(128));
  Feed(
      nav, 1.0, [&](int) { return grey; }, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(Count(nav.counts().sonar_updates, "invalid input"), 25);
  EXPECT_EQ(Count(nav.counts().sonar_updates, "accepted"), 0);
  const NavigationEstimate e = nav.Estimate();
  ExpectFinite(e);
  EXPECT_NEAR(e.p_world.z(), 1.0, 1e-6);
}

TEST(FlowNavigator, ZeroDtIsCountedNotFatal) {
  const cv::Mat texture = Texture(400, 9);
  FlowNavigator nav(DownwardCamera());
  nav.Initialise(0, Eigen::Vector3d(0, 0, 1), SO3d());
  Feed(
      nav, 1.0, [&](int k) { return texture(cv::Rect(100, 200 - k, 160, 120)).clone(); }, 1.0,
      /*duplicate_imu=*/true, /*duplicate_frames=*/true);
  EXPECT_EQ(Count(nav.counts().imu_predictions, "duplicate time"), 200);
  EXPECT_EQ(nav.counts().ahrs_rejected, 200);
  EXPECT_EQ(Count(nav.counts().vo_status, "bad_input"), 50);  // each repeated frame
  EXPECT_GE(Count(nav.counts().vo_status, "ok"), 45);         // the others still measure
  ExpectFinite(nav.Estimate());
}

TEST(FlowNavigator, NaNImuSamplesAreDropped) {
  FlowNavigator nav(DownwardCamera());
  nav.Initialise(0, Eigen::Vector3d(0, 0, 1), SO3d());
  const cv::Mat grey(120, 160, CV_8UC1, cv::Scalar(128));
  Feed(
      nav, 1.0, [&](int) { return grey; }, 1.0, false, false, /*nan_imu=*/true);
  EXPECT_EQ(Count(nav.counts().imu_predictions, "invalid input"), 20);
  ExpectFinite(nav.Estimate());
  EXPECT_NEAR(nav.Estimate().R_world_body.angle(), 0.0, 1e-9);
}

TEST(FlowNavigator, FramesWaitForTheImu) {
  const cv::Mat grey(120, 160, CV_8UC1, cv::Scalar(128));
  FlowNavigator nav(DownwardCamera());
  nav.Initialise(0, Eigen::Vector3d(0, 0, 1), SO3d());
  nav.AddImu({.t_ns = kImuPeriodNs, .accel_body = Eigen::Vector3d(0, 0, kG)});
  nav.AddFrame({.t_ns = 2 * kImuPeriodNs, .image = grey});
  EXPECT_TRUE(nav.Process().empty());  // the IMU has not reached the frame yet
  nav.AddImu({.t_ns = 2 * kImuPeriodNs, .accel_body = Eigen::Vector3d(0, 0, kG)});
  EXPECT_EQ(nav.Process().size(), 1u);
}

TEST(FlowNavigator, InputsBeforeInitialiseAreIgnored) {
  FlowNavigator nav(DownwardCamera());
  nav.AddImu({.t_ns = kImuPeriodNs, .accel_body = Eigen::Vector3d(0, 0, kG)});
  nav.AddRange({.t_ns = kImuPeriodNs, .range_m = 1.0});
  EXPECT_TRUE(nav.Process(true).empty());
  EXPECT_FALSE(nav.initialised());
  EXPECT_EQ(nav.counts().frames, 0);
}

}  // namespace
}  // namespace mavis::pipelines
