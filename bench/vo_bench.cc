// FlowOdometry::Process on one thread (cv::setNumThreads(1)), frames/s at 160x120, 320x240 and
// 640x480 (DESIGN.md section 5: >= 500 frames/s at 160x120; the vo brief: >= 150 at 320x240).
// The flight circles at 0.6 m/s, 1 m over the synthetic floor of the vo tests, turning at
// 1.26 rad/s (one lap in 150 frames at 50 Hz, so the pre-rendered frames repeat seamlessly and
// every timed call tracks a real motion with gyro de-rotation). Counters: frames/s, the mean
// velocity error in % of the speed, inliers per frame. Also the homography RANSAC alone.

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "mavis/base/rng.h"
#include "mavis/vo/flow_odometry.h"
#include "mavis/vo/homography_estimator.h"
#include "synthetic_floor.h"

namespace mavis::vo {
namespace {

constexpr int kLapFrames = 150;
constexpr Timestamp kFramePeriodNs = 20'000'000;  // 50 Hz
constexpr Timestamp kImuPeriodNs = 5'000'000;     // 200 Hz
constexpr double kSpeed = 0.6;                    // m/s
constexpr double kHeight = 1.0;                   // m, body above the floor

struct Lap {
  CameraCalibration calibration;
  std::vector<cv::Mat> images;
  double yaw_rate = 0.0;
  double radius = 0.0;
};

SE3d BodyPose(const Lap& lap, Timestamp t_ns) {
  const double yaw = lap.yaw_rate * ToSeconds(t_ns);
  return SE3d(SO3d::RotZ(yaw),
              Eigen::Vector3d(lap.radius * std::sin(yaw), -lap.radius * std::cos(yaw), kHeight));
}

const Lap& MakeLap(int width) {
  static std::map<int, Lap> laps;
  auto it = laps.find(width);
  if (it != laps.end()) return it->second;
  static const testing::SyntheticFloor floor;
  Lap lap;
  lap.calibration.camera = testing::TestPinhole(width, width * 3 / 4);
  lap.calibration.T_body_cam = testing::DownwardCameraMount();
  lap.yaw_rate = 2.0 * std::numbers::pi / (kLapFrames * ToSeconds(kFramePeriodNs));
  lap.radius = kSpeed / lap.yaw_rate;
  const testing::CameraRays rays = testing::CameraRays::Of(*lap.calibration.camera);
  for (int k = 0; k < kLapFrames; ++k) {
    lap.images.push_back(
        floor.Render(rays, BodyPose(lap, k * kFramePeriodNs) * lap.calibration.T_body_cam));
  }
  return laps.emplace(width, std::move(lap)).first->second;
}

void BM_FlowOdometryProcess(benchmark::State& state) {
  cv::setNumThreads(1);
  const Lap& lap = MakeLap(static_cast<int>(state.range(0)));
  FlowOdometry odometry(lap.calibration);
  std::vector<ImuSample> imu(4);
  std::vector<RangeSample> range(1);
  Timestamp t = 0;
  double error_sum = 0.0;
  int inliers_sum = 0;
  int measured = 0, frames = 0;
  for (auto _ : state) {
    for (int i = 0; i < 4; ++i) {
      imu[i].t_ns = t - (3 - i) * kImuPeriodNs;
      imu[i].omega_body = Eigen::Vector3d(0, 0, lap.yaw_rate);
      imu[i].accel_body = Eigen::Vector3d(0, 0, 9.80665);
    }
    range[0] = RangeSample{.t_ns = t, .range_m = kHeight, .valid = true};
    FlowOdometryInput input;
    input.frame.t_ns = t;
    input.frame.image = lap.images[frames % kLapFrames];
    input.imu = imu;
    input.ranges = range;
    input.R_world_body = BodyPose(lap, t).rotation();
    const FlowVelocity v = odometry.Process(input);
    if (v.has_velocity()) {
      const SE3d T1 = BodyPose(lap, t - kFramePeriodNs);
      const SE3d T2 = BodyPose(lap, t);
      const Eigen::Vector3d truth = T2.rotation().inverse() *
                                    (T2.translation() - T1.translation()) /
                                    ToSeconds(kFramePeriodNs);
      error_sum += (v.v_heading_body - truth).norm() / truth.norm();
      inliers_sum += v.num_inliers;
      ++measured;
    }
    ++frames;
    t += kFramePeriodNs;
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["error_%"] = measured > 0 ? 100.0 * error_sum / measured : -1.0;
  state.counters["inliers"] = measured > 0 ? static_cast<double>(inliers_sum) / measured : 0.0;
  state.counters["ok_%"] = 100.0 * measured / std::max(1, frames);
}
BENCHMARK(BM_FlowOdometryProcess)->Arg(160)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond);

// RANSAC + refinement alone on 100 noisy correspondences with 30 % outliers (normalised
// coordinates of a 160x120 camera, f = 120 px, 1 px threshold).
void BM_HomographyRansac(benchmark::State& state) {
  Rng rng(/*seed=*/3);
  const double f = 120.0;
  std::vector<Eigen::Vector2d> x1, x2;
  const Eigen::Matrix3d H =
      SO3d::Exp(Eigen::Vector3d(0.01, -0.02, 0.03)).matrix() +
      Eigen::Vector3d(0.01, 0.005, 0.002) * Eigen::Vector3d(0, 0, 1).transpose();
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d a(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.45, 0.45));
    Eigen::Vector2d b = (H * a.homogeneous()).hnormalized();
    b += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) * (0.2 / f);
    if (i % 10 < 3) b = Eigen::Vector2d(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.45, 0.45));
    x1.push_back(a);
    x2.push_back(b);
  }
  const HomographyEstimator estimator({.inlier_threshold = 1.0 / f});
  int iterations = 0;
  for (auto _ : state) {
    const HomographyResult r = estimator.Estimate(x1, x2);
    iterations = r.num_iterations;
    benchmark::DoNotOptimize(r.H.data());
  }
  state.counters["ransac_iterations"] = iterations;
}
BENCHMARK(BM_HomographyRansac)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mavis::vo
