// DroneEkf open-loop on real IMU data: EuRoC V1_01 (the whole 145 s IMU log of the shared micro
// sample, ADIS16448 at 200 Hz) drives the strapdown prediction; the OpenVINS-refined ground truth
// (20 Hz) gives the other inputs as a toy drone would have them: navdata-like heading-frame
// velocity, attitude and height with noise, and "SLAM" poses at 10 Hz in a map with an unknown
// Sim3 (scale 0.37, yaw 40 deg, offset), with noise and 75 ms of latency. The scale comes from the
// ML estimator on 1 s displacement pairs, then the EKF refines it with the map frame.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mavis/base/rng.h"
#include "mavis/fusion/drone_ekf.h"
#include "mavis/fusion/scale_estimator.h"
#include "mavis/io/euroc_csv.h"
#include "test_support.h"

namespace mavis::fusion {
namespace {

TEST(FusionEuroc, ImuDrivenEkfTracksTheFlightAndRecoversTheScale) {
  const auto dir = mavis::testing::SharedDataDir() / "euroc_v1_01_micro";
  const auto gt_csv = dir / "groundtruth_openvins" / "V1_01_easy.csv";
  if (!std::filesystem::exists(gt_csv)) GTEST_SKIP() << "no EuRoC sample at " << dir;
  const std::vector<ImuSample> imu = io::ReadEurocImuCsv(dir / "mav0/imu0/data.csv");
  const std::vector<GroundTruthSample> gt = io::ReadEurocGroundTruthCsv(gt_csv);
  ASSERT_GT(imu.size(), 20000u);
  ASSERT_GT(gt.size(), 2000u);

  // The IMU's x axis points up; the EKF's Euler angles want a vehicle frame with z up.
  Eigen::Matrix3d m;
  m << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  const SO3d R_imu_vehicle = SO3d::FromMatrix(m);
  const SO3d R_vehicle_imu = R_imu_vehicle.inverse();
  const auto vehicle_rotation = [&](const GroundTruthSample& g) {
    return g.T_world_body.rotation() * R_imu_vehicle;
  };

  const double true_scale = 0.37;
  const Sim3d S_world_map(true_scale, SO3d::RotZ(40.0 * std::numbers::pi / 180.0),
                          Eigen::Vector3d(0.5, -1.0, 0.2));
  DroneEkfOptions o;
  o.process = ProcessModel::kImu;
  o.imu_accel_psd = 0.02;
  o.imu_gyro_psd = 1e-5;
  o.navdata_velocity_sigma_mps = 0.05;
  o.attitude_sigma_rad = 0.01;
  o.yaw_sigma_rad = 0.02;
  o.height_sigma_m = 0.02;
  o.slam_position_sigma_m = 0.01;
  o.slam_attitude_sigma_rad = 0.01;
  o.initial_velocity_sigma_mps = 0.05;
  DroneEkf ekf(o);
  const GroundTruthSample& g0 = gt.front();
  ekf.Initialise(g0.t_ns, g0.T_world_body.translation(), g0.v_world_body,
                 RollPitchYawOf(vehicle_rotation(g0)));
  // The bias of the first ground-truth row, as a VIO would have it after initialisation.
  const Eigen::Vector3d gyro_bias = g0.gyro_bias, accel_bias = g0.accel_bias;

  Rng rng(21);
  ScaleEstimator scale_estimator({.sigma_slam = 0.01 / true_scale * 2.0, .sigma_metric = 0.02});
  std::size_t next_imu = 0;
  const Timestamp latency_ns = 75'000'000;
  struct PendingPose {
    Timestamp t_ns;
    SE3d T_map_body;
  };
  std::vector<PendingPose> pending;
  // Metric displacement from the integrated navdata velocity, SLAM displacement, over 1 s.
  Eigen::Vector3d metric_since_pair = Eigen::Vector3d::Zero();
  Eigen::Vector3d slam_at_pair = Eigen::Vector3d::Zero();
  bool has_pair_start = false;
  Timestamp pair_start_ns = 0;
  Eigen::Vector3d last_v = g0.v_world_body;
  Timestamp scale_known_ns = 0;
  double sum_sq = 0.0, max_err = 0.0;
  int n_eval = 0;
  int slam_rejected = 0;
  int num_navdata_gated = 0;
  // MAVIS_FUSION_FIGURE_DIR set: the trajectory for scripts/plot_fusion.py.
  std::ofstream figure;
  if (const char* out = std::getenv("MAVIS_FUSION_FIGURE_DIR")) {
    figure.open(std::filesystem::path(out) / "fusion_euroc.csv");
    figure << "t_s,gt_x,gt_y,gt_z,est_x,est_y,est_z,scale,scale_sigma,scale_known\n";
  }

  for (std::size_t k = 1; k < gt.size(); ++k) {
    const GroundTruthSample& g = gt[k];
    while (next_imu < imu.size() && imu[next_imu].t_ns <= g.t_ns) {
      ImuSample s = imu[next_imu++];
      s.omega_body = R_vehicle_imu * (s.omega_body - gyro_bias);
      s.accel_body = R_vehicle_imu * (s.accel_body - accel_bias);
      if (s.t_ns > g0.t_ns) {
        ASSERT_EQ(ekf.AddImu(s), FilterStatus::kAccepted);
      }
    }
    // Navdata-like metric inputs at 20 Hz, arriving 5 ms later.
    const SO3d R_wv = vehicle_rotation(g);
    const Eigen::Vector3d rpy = RollPitchYawOf(R_wv);
    const Eigen::Vector3d v_noisy = g.v_world_body + rng.Gaussian3(o.navdata_velocity_sigma_mps);
    const Eigen::Vector3d v_heading = SO3d::RotZ(-rpy.z()) * v_noisy;
    NavdataSample nav;
    nav.t_ns = g.t_ns;
    nav.v_body = Eigen::Vector3d(v_heading.x(), v_heading.y(), 0.0);
    nav.rpy_rad = rpy + Eigen::Vector3d(rng.Gaussian(0, o.attitude_sigma_rad),
                                        rng.Gaussian(0, o.attitude_sigma_rad),
                                        rng.Gaussian(0, o.yaw_sigma_rad));
    nav.altitude_m = g.T_world_body.translation().z() + rng.Gaussian(0, o.height_sigma_m);
    const Timestamp arrival = g.t_ns + 5'000'000;
    const EkfUpdateResult nr = ekf.AddNavdata(nav, arrival);
    EXPECT_TRUE(nr.status == FilterStatus::kAccepted || nr.status == FilterStatus::kRejectedByGate)
        << nr.reason;
    num_navdata_gated += nr.status == FilterStatus::kRejectedByGate;
    metric_since_pair += 0.5 * (last_v + v_noisy) * ToSeconds(g.t_ns - gt[k - 1].t_ns);
    last_v = v_noisy;

    // SLAM poses at 10 Hz, in the map frame.
    if (k % 2 == 0) {
      const SO3d R_map_world = S_world_map.rotation().inverse();
      const Eigen::Vector3d p_map =
          R_map_world * (g.T_world_body.translation() - S_world_map.translation()) / true_scale +
          rng.Gaussian3(o.slam_position_sigma_m / true_scale);
      const SO3d R_map_body = R_map_world * R_wv * SO3d::Exp(rng.Gaussian3(0.01));
      pending.push_back({g.t_ns, SE3d(R_map_body, p_map)});
      if (!has_pair_start) {
        has_pair_start = true;
        pair_start_ns = g.t_ns;
        slam_at_pair = p_map;
        metric_since_pair.setZero();
      } else if (g.t_ns - pair_start_ns >= 1'000'000'000) {
        scale_estimator.AddPair(p_map - slam_at_pair, metric_since_pair);
        pair_start_ns = g.t_ns;
        slam_at_pair = p_map;
        metric_since_pair.setZero();
      }
    }
    if (!ekf.scale_known() && scale_estimator.ready()) {
      ASSERT_EQ(ekf.InitialiseScale(scale_estimator.scale(),
                                    std::max(scale_estimator.scale_sigma(), 0.02)),
                FilterStatus::kAccepted);
      scale_known_ns = arrival;
    }
    while (!pending.empty() && pending.front().t_ns + latency_ns <= arrival) {
      const EkfUpdateResult r = ekf.AddSlamPose({.t_ns = pending.front().t_ns,
                                                 .arrival_ns = arrival,
                                                 .T_map_body = pending.front().T_map_body});
      if (ekf.scale_known() && r.status != FilterStatus::kAccepted) ++slam_rejected;
      pending.erase(pending.begin());
    }
    if (figure.is_open()) {
      const DroneEstimate e = ekf.Estimate(arrival);
      const Eigen::Vector3d p = g.T_world_body.translation();
      figure << fmt::format("{:.3f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.5f},{:.5f},{}\n",
                            ToSeconds(g.t_ns - g0.t_ns), p.x(), p.y(), p.z(), e.p_world().x(),
                            e.p_world().y(), e.p_world().z(), e.scale(), e.scale_sigma(),
                            ekf.scale_known() ? 1 : 0);
    }
    // Evaluate from 5 s after the scale is known.
    if (scale_known_ns > 0 && g.t_ns > scale_known_ns + 5'000'000'000) {
      const double e = (ekf.Estimate(arrival).p_world() - g.T_world_body.translation()).norm();
      sum_sq += e * e;
      max_err = std::max(max_err, e);
      ++n_eval;
    }
  }
  ASSERT_GT(n_eval, 1500);
  const double rms = std::sqrt(sum_sq / n_eval);
  const DroneEstimate final_state = ekf.State();
  const double scale_error = std::abs(final_state.scale() / true_scale - 1.0);
  const double initial_scale_error = std::abs(scale_estimator.scale() / true_scale - 1.0);
  RecordProperty("position_rms_m", std::to_string(rms));
  RecordProperty("position_max_m", std::to_string(max_err));
  RecordProperty("scale_error", std::to_string(scale_error));
  RecordProperty("ml_scale_error", std::to_string(initial_scale_error));
  std::printf(
      "EuRoC V1_01: position RMS %.4f m, max %.4f m over %d samples; scale error %.3f %% "
      "(ML estimate %.3f %%); %d SLAM poses, %d navdata gated\n",
      rms, max_err, n_eval, 100.0 * scale_error, 100.0 * initial_scale_error, slam_rejected,
      num_navdata_gated);
  // Measured: RMS 3.7 cm, max 7.7 cm, scale 0.47 % (ML estimate 0.5 %).
  EXPECT_LT(rms, 0.06);
  EXPECT_LT(max_err, 0.15);
  EXPECT_LT(scale_error, 0.01);
  EXPECT_LT(initial_scale_error, 0.03);
  EXPECT_LT(num_navdata_gated, static_cast<int>(gt.size()) / 50);
}

}  // namespace
}  // namespace mavis::fusion
