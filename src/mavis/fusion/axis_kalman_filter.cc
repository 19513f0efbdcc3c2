#include "mavis/fusion/axis_kalman_filter.h"

#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::fusion {

void AxisKalmanFilterOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(accel_noise_psd, 0.0);
  MAVIS_CHECK_OPTION_GE(bias_random_walk_psd, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_position_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_velocity_sigma_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_bias_sigma_mps2, 0.0);
  // Infinite values pass the comparisons above but would poison the covariance.
  MAVIS_CHECK_OPTION_LT(accel_noise_psd, std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_LT(bias_random_walk_psd, std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_LT(initial_position_sigma_m, std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_LT(initial_velocity_sigma_mps, std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_LT(initial_bias_sigma_mps2, std::numeric_limits<double>::infinity());
}

AxisKalmanFilter::AxisKalmanFilter(const AxisKalmanFilterOptions& options) : options_(options) {
  options_.Check();
  Reset(0.0, 0.0);
}

void AxisKalmanFilter::Reset(double position_m, double velocity_mps, double accel_bias_mps2) {
  const bool bias = options_.estimate_accel_bias;
  x_ = Vector(position_m, velocity_mps, bias ? accel_bias_mps2 : 0.0);
  P_.setZero();
  P_(0, 0) = options_.initial_position_sigma_m * options_.initial_position_sigma_m;
  P_(1, 1) = options_.initial_velocity_sigma_mps * options_.initial_velocity_sigma_mps;
  if (bias) P_(2, 2) = options_.initial_bias_sigma_mps2 * options_.initial_bias_sigma_mps2;
}

void AxisKalmanFilter::SetState(const Vector& x, const Matrix& P) {
  MAVIS_CHECK(x.allFinite() && P.allFinite(), "non-finite state or covariance");
  MAVIS_CHECK(
      options_.estimate_accel_bias || (x(2) == 0.0 && P.row(2).isZero(0.0) && P.col(2).isZero(0.0)),
      "bias entries set on a filter without a bias state");
  x_ = x;
  P_ = 0.5 * (P + P.transpose());
}

AxisKalmanFilter::Matrix AxisKalmanFilter::Transition(double dt_s) {
  Matrix F;
  F << 1.0, dt_s, -0.5 * dt_s * dt_s, 0.0, 1.0, -dt_s, 0.0, 0.0, 1.0;
  return F;
}

AxisKalmanFilter::Vector AxisKalmanFilter::InputGain(double dt_s) {
  return Vector(0.5 * dt_s * dt_s, dt_s, 0.0);
}

AxisKalmanFilter::Matrix AxisKalmanFilter::ProcessNoise(double dt_s) const {
  const double t = dt_s;
  const double t2 = t * t;
  const double t3 = t2 * t;
  Matrix Q = Matrix::Zero();
  const double qa = options_.accel_noise_psd;
  Q(0, 0) = qa * t3 / 3.0;
  Q(0, 1) = Q(1, 0) = qa * t2 / 2.0;
  Q(1, 1) = qa * t;
  if (options_.estimate_accel_bias) {
    const double qb = options_.bias_random_walk_psd;
    const double t4 = t3 * t;
    Q(0, 0) += qb * t4 * t / 20.0;
    Q(0, 1) += qb * t4 / 8.0;
    Q(1, 0) = Q(0, 1);
    Q(1, 1) += qb * t3 / 3.0;
    Q(0, 2) = Q(2, 0) = -qb * t3 / 6.0;
    Q(1, 2) = Q(2, 1) = -qb * t2 / 2.0;
    Q(2, 2) = qb * t;
  }
  return Q;
}

FilterStatus AxisKalmanFilter::Predict(double dt_s, double accel_mps2) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s) || !std::isfinite(accel_mps2)) {
    return FilterStatus::kInvalidInput;
  }
  const Matrix F = Transition(dt_s);
  x_ = F * x_ + InputGain(dt_s) * accel_mps2;
  P_ = F * P_ * F.transpose() + ProcessNoise(dt_s);
  P_ = 0.5 * (P_ + P_.transpose());
  return FilterStatus::kAccepted;
}

AxisUpdateResult AxisKalmanFilter::Innovation(const Row& h, double z, double variance) const {
  AxisUpdateResult r;
  if (!h.allFinite() || !std::isfinite(z) || !(variance > 0.0) || !std::isfinite(variance)) {
    r.status = FilterStatus::kInvalidInput;
    return r;
  }
  r.innovation = z - h.dot(x_);
  r.innovation_variance = h * P_ * h.transpose() + variance;
  r.nis = r.innovation * r.innovation / r.innovation_variance;
  r.status = FilterStatus::kAccepted;
  return r;
}

AxisUpdateResult AxisKalmanFilter::Update(const Row& h, double z, double variance,
                                          double gate_chi2) {
  AxisUpdateResult r = Innovation(h, z, variance);
  if (r.status != FilterStatus::kAccepted) return r;
  if (!(r.nis <= gate_chi2)) {
    r.status = FilterStatus::kRejectedByGate;
    return r;
  }
  const Vector K = P_ * h.transpose() / r.innovation_variance;
  x_ += K * r.innovation;
  // Joseph form: symmetric and PSD whatever the rounding.
  const Matrix I_KH = Matrix::Identity() - K * h;
  P_ = I_KH * P_ * I_KH.transpose() + variance * K * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  return r;
}

AxisUpdateResult AxisKalmanFilter::UpdatePosition(double position_m, double variance_m2,
                                                  double gate_chi2) {
  return Update(Row(1.0, 0.0, 0.0), position_m, variance_m2, gate_chi2);
}

AxisUpdateResult AxisKalmanFilter::UpdateVelocity(double velocity_mps, double variance_m2_s2,
                                                  double gate_chi2) {
  return Update(Row(0.0, 1.0, 0.0), velocity_mps, variance_m2_s2, gate_chi2);
}

}  // namespace mavis::fusion
