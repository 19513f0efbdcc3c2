#include "mavis/geometry/sim3.h"

#include <cmath>

#include "mavis/base/errors.h"

namespace mavis {

namespace {

// W(phi, sigma) = integral_0^1 exp(sigma tau) Exp(tau phi) dtau = C I + A [phi]x + B [phi]x^2,
// the matrix that maps rho to the translation in Sim3 Exp.
Eigen::Matrix3d SimilarityW(const Eigen::Vector3d& phi, double sigma) {
  const double theta = phi.norm();
  const double theta2 = theta * theta;
  const double C = std::abs(sigma) < 1e-12 ? 1.0 : std::expm1(sigma) / sigma;
  double A = 0.0;
  double B = 0.0;
  if (theta < 1e-4) {
    // sin(theta tau)/theta -> tau and (1 - cos(theta tau))/theta^2 -> tau^2/2.
    if (std::abs(sigma) < 1e-3) {
      A = 0.5 + sigma / 3.0 + sigma * sigma / 8.0 + sigma * sigma * sigma / 30.0;
      B = 1.0 / 6.0 + sigma / 8.0 + sigma * sigma / 20.0 + sigma * sigma * sigma / 72.0;
    } else {
      const double e = std::exp(sigma);
      const double s2 = sigma * sigma;
      A = (e * (sigma - 1.0) + 1.0) / s2;
      B = (e * (s2 - 2.0 * sigma + 2.0) - 2.0) / (2.0 * s2 * sigma);
    }
  } else {
    const double e = std::exp(sigma);
    const double s = std::sin(theta);
    const double c = std::cos(theta);
    const double d = sigma * sigma + theta2;
    const double int_sin = (e * (sigma * s - theta * c) + theta) / d;
    const double int_cos = (e * (sigma * c + theta * s) - sigma) / d;
    A = int_sin / theta;
    B = (C - int_cos) / theta2;
  }
  const Eigen::Matrix3d P = SO3d::Hat(phi);
  return C * Eigen::Matrix3d::Identity() + A * P + B * P * P;
}

}  // namespace

Sim3d::Sim3d(double scale, const SO3d& rotation, const Eigen::Vector3d& translation)
    : scale_(scale), rotation_(rotation), translation_(translation) {
  MAVIS_CHECK(scale > 0.0 && std::isfinite(scale), "Sim3 scale {} must be positive", scale);
}

Sim3d Sim3d::Exp(const Tangent& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.segment<3>(3);
  const double sigma = xi(6);
  return {std::exp(sigma), SO3d::Exp(phi), SimilarityW(phi, sigma) * rho};
}

Sim3d::Tangent Sim3d::Log() const {
  Tangent xi;
  const Eigen::Vector3d phi = rotation_.Log();
  const double sigma = std::log(scale_);
  xi.head<3>() = SimilarityW(phi, sigma).partialPivLu().solve(translation_);
  xi.segment<3>(3) = phi;
  xi(6) = sigma;
  return xi;
}

Sim3d::Matrix7d Sim3d::Adjoint() const {
  const Eigen::Matrix3d R = rotation_.matrix();
  Matrix7d adj = Matrix7d::Zero();
  adj.block<3, 3>(0, 0) = scale_ * R;
  adj.block<3, 3>(0, 3) = SO3d::Hat(translation_) * R;
  adj.block<3, 1>(0, 6) = -translation_;
  adj.block<3, 3>(3, 3) = R;
  adj(6, 6) = 1.0;
  return adj;
}

Sim3d Sim3d::inverse() const {
  const SO3d R_inv = rotation_.inverse();
  const double s_inv = 1.0 / scale_;
  return {s_inv, R_inv, -s_inv * (R_inv * translation_)};
}

Sim3d Sim3d::operator*(const Sim3d& other) const {
  return {scale_ * other.scale_, rotation_ * other.rotation_,
          scale_ * (rotation_ * other.translation_) + translation_};
}

SE3d Sim3d::TransformPose(const SE3d& T) const {
  return {rotation_ * T.rotation(), scale_ * (rotation_ * T.translation()) + translation_};
}

Eigen::Matrix4d Sim3d::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale_ * rotation_.matrix();
  m.topRightCorner<3, 1>() = translation_;
  return m;
}

}  // namespace mavis
