#include "mavis/geometry/se3.h"

#include <cmath>

namespace mavis {

namespace {

// Below this angle the coefficients of Q come from their Taylor series (four terms, exact to
// double precision here); above it the closed forms have lost at most ~1e-15 to cancellation.
constexpr double kSmallAngle = 0.1;

// Barfoot's Q block of the SE(3) left Jacobian, for the [rho; phi] ordering.
Eigen::Matrix3d LeftJacobianQ(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const double theta2 = theta * theta;
  double c1 = 0.0;  // (theta - sin) / theta^3
  double c2 = 0.0;  // (theta^2 + 2 cos - 2) / (2 theta^4)
  double c3 = 0.0;  // (2 theta - 3 sin + theta cos) / (2 theta^5)
  if (theta < kSmallAngle) {
    const double t4 = theta2 * theta2;
    const double t6 = t4 * theta2;
    c1 = 1.0 / 6.0 - theta2 / 120.0 + t4 / 5040.0 - t6 / 362880.0;
    c2 = 1.0 / 24.0 - theta2 / 720.0 + t4 / 40320.0 - t6 / 3628800.0;
    c3 = 1.0 / 120.0 - theta2 / 2520.0 + t4 / 120960.0 - t6 / 9979200.0;
  } else {
    const double s = std::sin(theta);
    const double c = std::cos(theta);
    // 2 - 2 cos = 4 sin^2(theta / 2): 2 cos - 2 would carry cos' absolute rounding error.
    const double s_half = std::sin(0.5 * theta);
    c1 = (theta - s) / (theta2 * theta);
    c2 = (theta2 - 4.0 * s_half * s_half) / (2.0 * theta2 * theta2);
    c3 = (2.0 * theta - 3.0 * s + theta * c) / (2.0 * theta2 * theta2 * theta);
  }
  const Eigen::Matrix3d P = SO3d::Hat(phi);
  const Eigen::Matrix3d R = SO3d::Hat(rho);
  const Eigen::Matrix3d PR = P * R;
  const Eigen::Matrix3d RP = R * P;
  const Eigen::Matrix3d PRP = PR * P;
  return 0.5 * R + c1 * (PR + RP + PRP) + c2 * (P * PR + RP * P - 3.0 * PRP) +
         c3 * (PRP * P + P * PRP);
}

}  // namespace

SE3d SE3d::FromMatrix(const Eigen::Matrix4d& T) {
  return {SO3d::FromMatrix(T.topLeftCorner<3, 3>()), T.topRightCorner<3, 1>()};
}

SE3d SE3d::FromMatrix3x4(const Eigen::Matrix<double, 3, 4>& T) {
  return {SO3d::FromMatrix(T.leftCols<3>()), T.col(3)};
}

SE3d SE3d::Exp(const Tangent& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return {SO3d::Exp(phi), SO3d::LeftJacobian(phi) * rho};
}

SE3d::Tangent SE3d::Log() const {
  Tangent xi;
  const Eigen::Vector3d phi = rotation_.Log();
  xi.head<3>() = SO3d::LeftJacobianInverse(phi) * translation_;
  xi.tail<3>() = phi;
  return xi;
}

Eigen::Matrix4d SE3d::Hat(const Tangent& xi) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = SO3d::Hat(xi.tail<3>());
  m.topRightCorner<3, 1>() = xi.head<3>();
  return m;
}

SE3d::Tangent SE3d::Vee(const Eigen::Matrix4d& m) {
  Tangent xi;
  xi.head<3>() = m.topRightCorner<3, 1>();
  xi.tail<3>() = SO3d::Vee(m.topLeftCorner<3, 3>());
  return xi;
}

SE3d::Matrix6d SE3d::Adjoint() const {
  const Eigen::Matrix3d R = rotation_.matrix();
  Matrix6d adj = Matrix6d::Zero();
  adj.topLeftCorner<3, 3>() = R;
  adj.topRightCorner<3, 3>() = SO3d::Hat(translation_) * R;
  adj.bottomRightCorner<3, 3>() = R;
  return adj;
}

SE3d::Matrix6d SE3d::LeftJacobian(const Tangent& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  const Eigen::Matrix3d J = SO3d::LeftJacobian(phi);
  Matrix6d jac = Matrix6d::Zero();
  jac.topLeftCorner<3, 3>() = J;
  jac.topRightCorner<3, 3>() = LeftJacobianQ(rho, phi);
  jac.bottomRightCorner<3, 3>() = J;
  return jac;
}

SE3d::Matrix6d SE3d::LeftJacobianInverse(const Tangent& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  const Eigen::Matrix3d J_inv = SO3d::LeftJacobianInverse(phi);
  Matrix6d jac = Matrix6d::Zero();
  jac.topLeftCorner<3, 3>() = J_inv;
  jac.topRightCorner<3, 3>() = -J_inv * LeftJacobianQ(rho, phi) * J_inv;
  jac.bottomRightCorner<3, 3>() = J_inv;
  return jac;
}

SE3d::Matrix6d SE3d::RightJacobian(const Tangent& xi) { return LeftJacobian(-xi); }

SE3d::Matrix6d SE3d::RightJacobianInverse(const Tangent& xi) { return LeftJacobianInverse(-xi); }

SE3d SE3d::inverse() const {
  const SO3d R_inv = rotation_.inverse();
  return {R_inv, -(R_inv * translation_)};
}

Eigen::Matrix4d SE3d::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation_.matrix();
  m.topRightCorner<3, 1>() = translation_;
  return m;
}

Eigen::Matrix<double, 3, 4> SE3d::matrix3x4() const { return matrix().topRows<3>(); }

SE3d SE3d::Interpolate(const SE3d& a, const SE3d& b, double alpha) {
  return a * Exp(alpha * (a.inverse() * b).Log());
}

}  // namespace mavis
