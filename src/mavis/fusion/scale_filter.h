#pragma once

// ScaleFilter: the thesis' own scale filter (thesis-notes 2.6, `Drone_ScaleFilter.cpp`), one
// 3-state EKF per world axis, s = [p (m), v (m/s), lambda (m per map unit)], in SI units:
//
//   predict:  F = [1 dt 0; 0 1 0; 0 0 1], Q = sigma_a^2 [dt^4/4 dt^3/2 0; dt^3/2 dt^2 0; 0 0 0]
//             (white acceleration per step; lambda is a constant)
//   vision:   z = [p_map, v_map] (map units, the map axes aligned with the world's and its origin
//             at the world's), h(s) = [p / lambda, v / lambda],
//             H = [1/lambda 0 -p/lambda^2; 0 1/lambda -v/lambda^2], R = diag(sigma_p^2, sigma_v^2)
//             / lambda^2 (a diagonal R from metric sigmas; the thesis code's R = 1000 ones(2, 2) is
//             singular and was not used);
//   velocity: z = v (navdata velocity rotated to the world), H = [0 1 0], R = sigma^2.
//
// The three per-axis scales are combined by inverse variance (scale()). Times are int64 ns and
// must not go backwards (kOutOfOrder); non-finite input is kInvalidInput; both leave the state
// unchanged. Delays are handled by DroneEkf, which also estimates the scale with full covariance;
// this filter is the thesis' baseline and an independent check.

#include <array>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/fusion/filter_status.h"

namespace mavis::fusion {

struct ScaleFilterOptions {
  double initial_scale = 1.0;
  double initial_scale_sigma = 0.5;
  double initial_position_sigma_m = 0.05;
  double initial_velocity_sigma_mps = 0.1;
  double accel_sigma_mps2 = 0.316;  // the thesis' Q = 1e5 mm^2/s^4
  double vision_position_sigma_m = 0.02;
  double vision_velocity_sigma_mps = 0.05;
  double velocity_sigma_mps = 0.05;
  double gate_probability = 0.999;

  void Check() const;
};

// One axis. State and covariance in SI units.
class ScaleAxisFilter {
 public:
  using Vector = Eigen::Vector3d;
  using Matrix = Eigen::Matrix3d;

  explicit ScaleAxisFilter(const ScaleFilterOptions& options = {});
  void Reset(double p_m, double v_mps, double scale);
  FilterStatus Predict(double dt_s);
  // p_map (and v_map when has_velocity) in map units along this axis.
  FilterStatus UpdateVision(double p_map, double v_map, bool has_velocity, double* nis = nullptr);
  FilterStatus UpdateVelocity(double v_mps, double* nis = nullptr);

  const Vector& state() const { return x_; }
  const Matrix& covariance() const { return P_; }
  double scale() const { return x_(2); }
  double scale_variance() const { return P_(2, 2); }

 private:
  ScaleFilterOptions options_;
  Vector x_ = Vector::Zero();
  Matrix P_ = Matrix::Zero();
};

class ScaleFilter {
 public:
  explicit ScaleFilter(const ScaleFilterOptions& options = {});

  void Initialise(Timestamp t_ns, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v_world);
  FilterStatus Predict(Timestamp t_ns);
  // Predicts to t_ns, then updates every axis.
  FilterStatus UpdateVision(Timestamp t_ns, const Eigen::Vector3d& p_map,
                            const Eigen::Vector3d* v_map = nullptr);
  FilterStatus UpdateVelocity(Timestamp t_ns, const Eigen::Vector3d& v_world);

  bool initialised() const { return initialised_; }
  Timestamp t_ns() const { return t_ns_; }
  const ScaleAxisFilter& axis(int i) const { return axes_.at(i); }
  Eigen::Vector3d p_world() const;
  Eigen::Vector3d v_world() const;
  // Inverse-variance combination of the three axes' scales and its 1-sigma.
  double scale() const;
  double scale_sigma() const;

 private:
  ScaleFilterOptions options_;
  std::array<ScaleAxisFilter, 3> axes_;
  bool initialised_ = false;
  Timestamp t_ns_ = 0;
};

}  // namespace mavis::fusion
