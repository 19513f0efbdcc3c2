// Integrating EuRoC V1_01's whole gyroscope log from the ground-truth orientation, with the
// gyro biases OpenVINS' vicon2gt estimated, stays close to the ground-truth orientation over
// 10 s windows: a check of the IMU reader, the time base and SO3 integration on real data.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/io/euroc_csv.h"
#include "mavis/io/euroc_dataset.h"
#include "test_support.h"

namespace mavis {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// Ground truth at `t_ns` by interpolation between the bracketing samples (20 Hz).
GroundTruthSample InterpolateGroundTruth(const std::vector<GroundTruthSample>& gt, Timestamp t_ns) {
  const auto it =
      std::lower_bound(gt.begin(), gt.end(), t_ns,
                       [](const GroundTruthSample& s, Timestamp t) { return s.t_ns < t; });
  if (it == gt.begin()) return gt.front();
  if (it == gt.end()) return gt.back();
  const GroundTruthSample& b = *it;
  const GroundTruthSample& a = *(it - 1);
  const double alpha = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  GroundTruthSample out = a;
  out.t_ns = t_ns;
  out.T_world_body = SE3d::Interpolate(a.T_world_body, b.T_world_body, alpha);
  out.gyro_bias = (1.0 - alpha) * a.gyro_bias + alpha * b.gyro_bias;
  return out;
}

struct WindowResult {
  double error_deg = 0.0;
  double rotation_deg = 0.0;  // how much the vehicle turned in the window
};

WindowResult IntegrateWindow(const std::vector<ImuSample>& imu,
                             const std::vector<GroundTruthSample>& gt, Timestamp t0, Timestamp t1) {
  SO3d R_world_body = InterpolateGroundTruth(gt, t0).T_world_body.rotation();
  auto it = std::lower_bound(imu.begin(), imu.end(), t0,
                             [](const ImuSample& s, Timestamp t) { return s.t_ns < t; });
  Timestamp t = t0;
  for (; it + 1 < imu.end() && t < t1; ++it) {
    // Trapezoidal rate over [t, next), with the bias of the interval's middle.
    const Timestamp t_next = std::min(it[1].t_ns, t1);
    if (t_next <= t) continue;
    const Eigen::Vector3d bias = InterpolateGroundTruth(gt, (t + t_next) / 2).gyro_bias;
    const Eigen::Vector3d omega = 0.5 * (it[0].omega_body + it[1].omega_body) - bias;
    R_world_body = R_world_body * SO3d::Exp(omega * ToSeconds(t_next - t));
    t = t_next;
  }
  const SO3d R_gt0 = InterpolateGroundTruth(gt, t0).T_world_body.rotation();
  const SO3d R_gt1 = InterpolateGroundTruth(gt, t1).T_world_body.rotation();
  return {(R_gt1.inverse() * R_world_body).angle() * kRadToDeg,
          (R_gt0.inverse() * R_gt1).angle() * kRadToDeg};
}

TEST(EurocGyro, IntegrationFollowsGroundTruthOver10sWindows) {
  const auto dir = testing::SharedDataDir() / "euroc_v1_01_micro";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no EuRoC sample at " << dir;
  io::EurocReaderOptions options;
  options.skip_sensors = {"cam0", "cam1"};
  const io::EurocDataset dataset = io::ReadEurocDataset(dir, options);
  ASSERT_EQ(dataset.imus.size(), 1u);
  const std::vector<ImuSample>& imu = dataset.imus[0].samples;
  const std::vector<GroundTruthSample> gt =
      io::ReadEurocGroundTruthCsv(dir / "groundtruth_openvins" / "V1_01_easy.csv");
  ASSERT_GT(gt.size(), 2000u);

  const Timestamp start = std::max(imu.front().t_ns, gt.front().t_ns);
  const Timestamp end = std::min(imu.back().t_ns, gt.back().t_ns);
  const Timestamp window = 10 * kNanosecondsPerSecond;
  std::vector<double> errors_deg;
  double max_turn_deg = 0.0;
  for (Timestamp t0 = start; t0 + window <= end; t0 += window) {
    const WindowResult r = IntegrateWindow(imu, gt, t0, t0 + window);
    errors_deg.push_back(r.error_deg);
    max_turn_deg = std::max(max_turn_deg, r.rotation_deg);
  }
  ASSERT_GE(errors_deg.size(), 13u);  // 145 s of flight
  const double max_error_deg = *std::max_element(errors_deg.begin(), errors_deg.end());
  std::sort(errors_deg.begin(), errors_deg.end());
  const double median_error_deg = errors_deg[errors_deg.size() / 2];
  RecordProperty("max_error_deg", std::to_string(max_error_deg));
  RecordProperty("median_error_deg", std::to_string(median_error_deg));
  // Measured on V1_01: see docs/io.md. The windows turn by up to tens of degrees, so a wrong
  // axis order, sign or time unit gives errors of many degrees.
  EXPECT_GT(max_turn_deg, 30.0);
  EXPECT_LT(median_error_deg, 0.5);
  EXPECT_LT(max_error_deg, 1.0);
}

TEST(EurocGyro, IntegrationWithoutBiasCorrectionDrifts) {
  // The bias of V1_01 (about 0.08 rad/s on z) must matter: otherwise the check above is blind.
  const auto dir = testing::SharedDataDir() / "euroc_v1_01_micro";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no EuRoC sample at " << dir;
  io::EurocReaderOptions options;
  options.skip_sensors = {"cam0", "cam1"};
  const io::EurocDataset dataset = io::ReadEurocDataset(dir, options);
  std::vector<GroundTruthSample> gt =
      io::ReadEurocGroundTruthCsv(dir / "groundtruth_openvins" / "V1_01_easy.csv");
  for (GroundTruthSample& s : gt) s.gyro_bias.setZero();
  const Timestamp t0 = std::max(dataset.imus[0].samples.front().t_ns, gt.front().t_ns);
  const WindowResult r =
      IntegrateWindow(dataset.imus[0].samples, gt, t0, t0 + 10 * kNanosecondsPerSecond);
  EXPECT_GT(r.error_deg, 20.0);
}

}  // namespace
}  // namespace mavis
