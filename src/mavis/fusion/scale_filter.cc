#include "mavis/fusion/scale_filter.h"

#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "mavis/base/errors.h"
#include "mavis/fusion/chi_square.h"

namespace mavis::fusion {

void ScaleFilterOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(initial_scale, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_scale_sigma, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_position_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_velocity_sigma_mps, 0.0);
  MAVIS_CHECK_OPTION_GE(accel_sigma_mps2, 0.0);
  MAVIS_CHECK_OPTION_GT(vision_position_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GT(vision_velocity_sigma_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(velocity_sigma_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(gate_probability, 0.0);
  MAVIS_CHECK_OPTION_LT(gate_probability, 1.0);
}

ScaleAxisFilter::ScaleAxisFilter(const ScaleFilterOptions& options) : options_(options) {
  options_.Check();
  Reset(0.0, 0.0, options_.initial_scale);
}

void ScaleAxisFilter::Reset(double p_m, double v_mps, double scale) {
  x_ = Vector(p_m, v_mps, scale);
  P_.setZero();
  P_(0, 0) = options_.initial_position_sigma_m * options_.initial_position_sigma_m;
  P_(1, 1) = options_.initial_velocity_sigma_mps * options_.initial_velocity_sigma_mps;
  P_(2, 2) = options_.initial_scale_sigma * options_.initial_scale_sigma;
}

FilterStatus ScaleAxisFilter::Predict(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) return FilterStatus::kInvalidInput;
  Matrix F = Matrix::Identity();
  F(0, 1) = dt;
  const double q = options_.accel_sigma_mps2 * options_.accel_sigma_mps2;
  Matrix Q = Matrix::Zero();
  Q(0, 0) = q * dt * dt * dt * dt / 4.0;
  Q(0, 1) = Q(1, 0) = q * dt * dt * dt / 2.0;
  Q(1, 1) = q * dt * dt;
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
  P_ = 0.5 * (P_ + P_.transpose());
  return FilterStatus::kAccepted;
}

namespace {

template <int M>
FilterStatus Update(Eigen::Vector3d& x, Eigen::Matrix3d& P, const Eigen::Matrix<double, M, 1>& nu,
                    const Eigen::Matrix<double, M, 3>& H, const Eigen::Matrix<double, M, M>& R,
                    double gate, double* nis_out) {
  const Eigen::Matrix<double, M, M> S = H * P * H.transpose() + R;
  const Eigen::Matrix<double, M, M> S_inv = S.inverse();
  const double nis = nu.dot(S_inv * nu);
  if (nis_out != nullptr) *nis_out = nis;
  if (!std::isfinite(nis)) return FilterStatus::kInvalidInput;
  if (!(nis <= gate)) return FilterStatus::kRejectedByGate;
  const Eigen::Matrix<double, 3, M> K = P * H.transpose() * S_inv;
  x += K * nu;
  const Eigen::Matrix3d I_KH = Eigen::Matrix3d::Identity() - K * H;
  P = I_KH * P * I_KH.transpose() + K * R * K.transpose();
  P = 0.5 * (P + P.transpose());
  return FilterStatus::kAccepted;
}

}  // namespace

FilterStatus ScaleAxisFilter::UpdateVision(double p_map, double v_map, bool has_velocity,
                                           double* nis) {
  if (!std::isfinite(p_map) || (has_velocity && !std::isfinite(v_map))) {
    return FilterStatus::kInvalidInput;
  }
  const double l = x_(2);
  if (!(l > 0.0)) return FilterStatus::kInvalidInput;
  const double sp = options_.vision_position_sigma_m / l;
  if (has_velocity) {
    const double sv = options_.vision_velocity_sigma_mps / l;
    Eigen::Matrix<double, 2, 3> H;
    H << 1.0 / l, 0.0, -x_(0) / (l * l), 0.0, 1.0 / l, -x_(1) / (l * l);
    const Eigen::Vector2d nu(p_map - x_(0) / l, v_map - x_(1) / l);
    const Eigen::Matrix2d R = Eigen::Vector2d(sp * sp, sv * sv).asDiagonal();
    return Update<2>(x_, P_, nu, H, R, ChiSquareQuantile(2, options_.gate_probability), nis);
  }
  Eigen::Matrix<double, 1, 3> H(1.0 / l, 0.0, -x_(0) / (l * l));
  const Eigen::Matrix<double, 1, 1> nu(p_map - x_(0) / l);
  const Eigen::Matrix<double, 1, 1> R(sp * sp);
  return Update<1>(x_, P_, nu, H, R, ChiSquareQuantile(1, options_.gate_probability), nis);
}

FilterStatus ScaleAxisFilter::UpdateVelocity(double v_mps, double* nis) {
  if (!std::isfinite(v_mps)) return FilterStatus::kInvalidInput;
  const Eigen::Matrix<double, 1, 3> H(0.0, 1.0, 0.0);
  const Eigen::Matrix<double, 1, 1> nu(v_mps - x_(1));
  const Eigen::Matrix<double, 1, 1> R(options_.velocity_sigma_mps * options_.velocity_sigma_mps);
  return Update<1>(x_, P_, nu, H, R, ChiSquareQuantile(1, options_.gate_probability), nis);
}

ScaleFilter::ScaleFilter(const ScaleFilterOptions& options)
    : options_(options),
      axes_{ScaleAxisFilter(options), ScaleAxisFilter(options), ScaleAxisFilter(options)} {
  options_.Check();
}

void ScaleFilter::Initialise(Timestamp t_ns, const Eigen::Vector3d& p_world,
                             const Eigen::Vector3d& v_world) {
  MAVIS_CHECK(p_world.allFinite() && v_world.allFinite(), "non-finite initial state");
  for (int i = 0; i < 3; ++i) axes_[i].Reset(p_world(i), v_world(i), options_.initial_scale);
  t_ns_ = t_ns;
  initialised_ = true;
}

FilterStatus ScaleFilter::Predict(Timestamp t_ns) {
  if (!initialised_) return FilterStatus::kNotInitialised;
  if (t_ns < t_ns_) return FilterStatus::kOutOfOrder;
  if (t_ns == t_ns_) return FilterStatus::kAccepted;
  const double dt = ToSeconds(t_ns - t_ns_);
  for (auto& a : axes_) a.Predict(dt);
  t_ns_ = t_ns;
  return FilterStatus::kAccepted;
}

FilterStatus ScaleFilter::UpdateVision(Timestamp t_ns, const Eigen::Vector3d& p_map,
                                       const Eigen::Vector3d* v_map) {
  if (!initialised_) return FilterStatus::kNotInitialised;
  if (!p_map.allFinite() || (v_map != nullptr && !v_map->allFinite())) {
    return FilterStatus::kInvalidInput;
  }
  const FilterStatus s = Predict(t_ns);
  if (s != FilterStatus::kAccepted) return s;
  FilterStatus result = FilterStatus::kAccepted;
  for (int i = 0; i < 3; ++i) {
    const FilterStatus a =
        axes_[i].UpdateVision(p_map(i), v_map != nullptr ? (*v_map)(i) : 0.0, v_map != nullptr);
    if (a != FilterStatus::kAccepted) result = a;
  }
  return result;
}

FilterStatus ScaleFilter::UpdateVelocity(Timestamp t_ns, const Eigen::Vector3d& v_world) {
  if (!initialised_) return FilterStatus::kNotInitialised;
  if (!v_world.allFinite()) return FilterStatus::kInvalidInput;
  const FilterStatus s = Predict(t_ns);
  if (s != FilterStatus::kAccepted) return s;
  FilterStatus result = FilterStatus::kAccepted;
  for (int i = 0; i < 3; ++i) {
    const FilterStatus a = axes_[i].UpdateVelocity(v_world(i));
    if (a != FilterStatus::kAccepted) result = a;
  }
  return result;
}

Eigen::Vector3d ScaleFilter::p_world() const {
  return {axes_[0].state()(0), axes_[1].state()(0), axes_[2].state()(0)};
}

Eigen::Vector3d ScaleFilter::v_world() const {
  return {axes_[0].state()(1), axes_[1].state()(1), axes_[2].state()(1)};
}

double ScaleFilter::scale() const {
  double w = 0.0, s = 0.0;
  for (const auto& a : axes_) {
    w += 1.0 / a.scale_variance();
    s += a.scale() / a.scale_variance();
  }
  return s / w;
}

double ScaleFilter::scale_sigma() const {
  double w = 0.0;
  for (const auto& a : axes_) w += 1.0 / a.scale_variance();
  return 1.0 / std::sqrt(w);
}

}  // namespace mavis::fusion
