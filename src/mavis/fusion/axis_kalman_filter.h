#pragma once

// AxisKalmanFilter: the linear Kalman filter of one Cartesian axis (thesis ch. 3, thesis-notes
// 1.3 item 5). State x = [p, v, b]: position (m), velocity (m/s) and, optionally, the
// accelerometer bias along the axis (m/s^2). The input is the measured acceleration along the
// axis, a_meas = a_true + b + noise (world frame with gravity removed, see WorldAcceleration in
// flow_kalman_filter.h), held constant over each prediction step:
//
//   p' = v,  v' = a_meas - b - w_a,  b' = w_b        (w_a, w_b continuous white noise)
//   x_{k+1} = F(dt) x_k + B(dt) a_meas
//   F(dt) = [1 dt -dt^2/2; 0 1 -dt; 0 0 1],  B(dt) = [dt^2/2; dt; 0]
//
// Q(dt) is the exact discretisation of the white noises (power spectral densities q_a, q_b):
//   q_a [dt^3/3 dt^2/2 0; dt^2/2 dt 0; 0 0 0]
//   + q_b [dt^5/20 dt^4/8 -dt^3/6; dt^4/8 dt^3/3 -dt^2/2; -dt^3/6 -dt^2/2 dt]
// so that k steps of dt give exactly the covariance of one step of k dt. Without the bias state
// b stays 0 with zero variance and the filter is exactly the 2-state [p, v] filter.
//
// Measurements are scalar rows h x (position h = [1 0 0], velocity h = [0 1 0], or any row, e.g.
// a delayed measurement mapped to the current state), each with a chi-square gate on the
// normalised innovation squared. Updates use the Joseph form, so P stays symmetric and PSD.

#include <limits>

#include <Eigen/Core>

#include "mavis/fusion/filter_status.h"

namespace mavis::fusion {

struct AxisKalmanFilterOptions {
  // Continuous white acceleration noise (IMU noise plus unmodelled motion), (m/s^2)^2/Hz.
  double accel_noise_psd = 0.1;
  bool estimate_accel_bias = false;
  double bias_random_walk_psd = 1e-4;  // (m/s^3)^2/Hz
  // Covariance after Reset().
  double initial_position_sigma_m = 1.0;
  double initial_velocity_sigma_mps = 0.5;
  double initial_bias_sigma_mps2 = 0.2;

  void Check() const;  // throws InvalidOptions naming the field
};

// One scalar measurement update.
struct AxisUpdateResult {
  FilterStatus status = FilterStatus::kInvalidInput;
  double innovation = 0.0;           // z - h x, before the update
  double innovation_variance = 0.0;  // h P h^T + r
  double nis = 0.0;                  // normalised innovation squared, innovation^2 / variance
};

class AxisKalmanFilter {
 public:
  using Vector = Eigen::Vector3d;
  using Matrix = Eigen::Matrix3d;
  using Row = Eigen::RowVector3d;

  explicit AxisKalmanFilter(const AxisKalmanFilterOptions& options = {});

  // State (p, v, b) with the initial covariance of the options (b ignored without bias state).
  void Reset(double position_m, double velocity_mps, double accel_bias_mps2 = 0.0);
  // Full state and covariance; without the bias state x(2) and row/column 2 of P must be zero.
  void SetState(const Vector& x, const Matrix& P);

  // Propagates by dt_s > 0 with the measured acceleration. kInvalidInput (state unchanged) for
  // a non-positive or non-finite dt or a non-finite acceleration.
  FilterStatus Predict(double dt_s, double accel_mps2);

  // z = h x + noise of the given variance (> 0). Rejected (state unchanged) when the normalised
  // innovation squared exceeds gate_chi2 (infinity: no gate).
  AxisUpdateResult Update(const Row& h, double z, double variance,
                          double gate_chi2 = std::numeric_limits<double>::infinity());
  AxisUpdateResult UpdatePosition(double position_m, double variance_m2,
                                  double gate_chi2 = std::numeric_limits<double>::infinity());
  AxisUpdateResult UpdateVelocity(double velocity_mps, double variance_m2_s2,
                                  double gate_chi2 = std::numeric_limits<double>::infinity());
  // Innovation statistics of a measurement without applying it.
  AxisUpdateResult Innovation(const Row& h, double z, double variance) const;

  static Matrix Transition(double dt_s);
  static Vector InputGain(double dt_s);
  Matrix ProcessNoise(double dt_s) const;

  const Vector& state() const { return x_; }
  const Matrix& covariance() const { return P_; }
  double position() const { return x_(0); }
  double velocity() const { return x_(1); }
  double accel_bias() const { return x_(2); }
  double position_variance() const { return P_(0, 0); }
  double velocity_variance() const { return P_(1, 1); }
  int num_states() const { return options_.estimate_accel_bias ? 3 : 2; }
  const AxisKalmanFilterOptions& options() const { return options_; }

 private:
  AxisKalmanFilterOptions options_;
  Vector x_ = Vector::Zero();
  Matrix P_ = Matrix::Zero();
};

}  // namespace mavis::fusion
