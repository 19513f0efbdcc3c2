#pragma once

// ImuModel: a MEMS IMU with the Kalibr/EuRoC noise model, mounted on a vehicle at T_body_imu.
// For each sample at the nominal period dt = 1 / rate_hz:
//   b_k = b_{k-1} + sigma_b sqrt(dt_k) n_b          (bias random walk, dt_k = time since the last
//                                                     sample; dt for the first)
//   y_k = y_true + b_k + sigma / sqrt(dt) n           (white noise of density sigma)
// with n, n_b ~ N(0, I), sigma / sigma_b the noise density / random walk of ImuNoise (EuRoC's
// ADIS16448 values by default). y_true is the body rate and the specific force at the IMU's
// origin (lever arm included), in the IMU frame. Four independent streams are forked from the
// seed (gyro noise, accel noise, gyro bias, accel bias), so changing one density leaves the
// other streams untouched.

#include <cstdint>

#include <Eigen/Core>

#include "mavis/base/rng.h"
#include "mavis/geometry/se3.h"
#include "mavis/sensors/calibration.h"
#include "mavis/sensors/measurement.h"
#include "mavis/sim/kinematic_state.h"

namespace mavis::sim {

struct ImuModelOptions {
  double rate_hz = 200.0;
  double latency_s = 0.0;  // delivery delay; samples are stamped at the measurement time
  std::uint64_t seed = 1;
  SE3d T_body_imu = SE3d();  // identity: the body frame is the IMU frame, as in EuRoC
  ImuNoise noise = {};
  bool noise_enabled = true;  // false: exact samples with the (constant) initial biases
  Eigen::Vector3d initial_gyro_bias = Eigen::Vector3d::Zero();   // rad/s
  Eigen::Vector3d initial_accel_bias = Eigen::Vector3d::Zero();  // m/s^2
  double gravity_mps2 = kStandardGravity;

  void Check() const;
};

class ImuModel {
 public:
  explicit ImuModel(const ImuModelOptions& options = {});

  // The measurement of a body in the given state, stamped body.t_ns; advances the biases.
  // Samples must come in time order.
  ImuSample Sample(const KinematicState& body);

  // The noise- and bias-free measurement (no state change).
  ImuSample Ideal(const KinematicState& body) const;

  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  const Eigen::Vector3d& accel_bias() const { return accel_bias_; }
  const ImuModelOptions& options() const { return options_; }
  Timestamp latency_ns() const { return FromSeconds(options_.latency_s); }

 private:
  ImuModelOptions options_;
  Rng gyro_noise_rng_;
  Rng accel_noise_rng_;
  Rng gyro_bias_rng_;
  Rng accel_bias_rng_;
  Eigen::Vector3d gyro_bias_;
  Eigen::Vector3d accel_bias_;
  Timestamp last_ns_ = 0;
  bool has_last_ = false;
};

}  // namespace mavis::sim
