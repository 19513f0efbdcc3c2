#include "mavis/geometry/sim3.h"

#include <cmath>

#include "mavis/base/errors.h"

namespace mavis {

namespace {

// W(phi, sigma) = integral_0^1 exp(sigma tau) Exp(tau phi) dtau = C I + A [phi]x + B [phi]x^2,
// the matrix that maps rho to the translation in Sim3 Exp.
//
// With z = sigma + i theta and f(z) = (e^z - 1) / z = integral_0^1 e^(z tau) dtau:
//   C = f(sigma),  A = Im f(z) / theta,  B = (f(sigma) - Re f(z)) / theta^2.
// The closed forms of A lose eps / |z|^2 to cancellation, so for |z| < 1 the three come from the
// power series f(z) = sum z^n / (n+1)!, with Im(z^n) / theta and (sigma^n - Re z^n) / theta^2
// carried by recurrences that never divide by theta.
Eigen::Matrix3d SimilarityW(const Eigen::Vector3d& phi, double sigma) {
  const double theta = phi.norm();
  const double theta2 = theta * theta;
  double A = 0.0;
  double B = 0.0;
  double C = 0.0;
  if (theta2 + sigma * sigma < 1.0) {
    double re = 1.0;          // Re z^n
    double im = 0.0;          // Im z^n / theta
    double re_deficit = 0.0;  // (sigma^n - Re z^n) / theta^2
    double sigma_n = 1.0;     // sigma^n
    double inv_factorial = 1.0;
    // |z|^n / (n+1)! < 1e-19 by n = 20.
    for (int n = 0; n <= 20; ++n) {
      inv_factorial /= (n + 1);  // 1 / (n+1)!
      C += sigma_n * inv_factorial;
      A += im * inv_factorial;
      B += re_deficit * inv_factorial;
      const double re_next = sigma * re - theta2 * im;
      const double im_next = sigma * im + re;
      re_deficit = sigma * re_deficit + im;
      re = re_next;
      im = im_next;
      sigma_n *= sigma;
    }
  } else {
    // Here |z| >= 1, so the closed forms are accurate. Below 1e-6 rad, |sigma| ~ 1 and the
    // theta -> 0 limits err by O(theta^2) < 1e-12, further damped by the [phi]x factors.
    const double e = std::exp(sigma);
    // sigma may be 0 here when theta >= 1.
    C = std::abs(sigma) < 1e-8 ? 1.0 + 0.5 * sigma : std::expm1(sigma) / sigma;
    if (theta < 1e-6) {
      const double s2 = sigma * sigma;
      A = (e * (sigma - 1.0) + 1.0) / s2;
      B = (e * (s2 - 2.0 * sigma + 2.0) - 2.0) / (2.0 * s2 * sigma);
    } else {
      const double s = std::sin(theta);
      const double c = std::cos(theta);
      const double d = sigma * sigma + theta2;
      const double int_sin = (e * (sigma * s - theta * c) + theta) / d;
      const double int_cos = (e * (sigma * c + theta * s) - sigma) / d;
      A = int_sin / theta;
      B = (C - int_cos) / theta2;
    }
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
