#include "mavis/geometry/so3.h"

#include <cmath>

namespace mavis {

namespace {
// Below this angle the closed forms lose precision to cancellation; their Taylor series are
// exact to double precision there.
constexpr double kSmallAngle = 1e-5;
}  // namespace

SO3d::SO3d(const Eigen::Quaterniond& q) : q_(q.normalized()) {}

SO3d SO3d::FromMatrix(const Eigen::Matrix3d& R) { return SO3d(Eigen::Quaterniond(R)); }

SO3d SO3d::RotX(double angle_rad) { return Exp(Eigen::Vector3d(angle_rad, 0, 0)); }
SO3d SO3d::RotY(double angle_rad) { return Exp(Eigen::Vector3d(0, angle_rad, 0)); }
SO3d SO3d::RotZ(double angle_rad) { return Exp(Eigen::Vector3d(0, 0, angle_rad)); }

SO3d SO3d::Exp(const Tangent& omega) {
  const double theta = omega.norm();
  const double half = 0.5 * theta;
  double w = 0.0;
  double k = 0.0;  // sin(theta/2) / theta
  if (theta < kSmallAngle) {
    const double theta2 = theta * theta;
    w = 1.0 - theta2 / 8.0;
    k = 0.5 - theta2 / 48.0;
  } else {
    w = std::cos(half);
    k = std::sin(half) / theta;
  }
  return SO3d(Eigen::Quaterniond(w, k * omega.x(), k * omega.y(), k * omega.z()));
}

SO3d::Tangent SO3d::Log() const {
  // q and -q are the same rotation: pick w >= 0 so that the angle lies in [0, pi].
  const double sign = q_.w() < 0.0 ? -1.0 : 1.0;
  const double w = sign * q_.w();
  const Eigen::Vector3d v = sign * q_.vec();
  const double n = v.norm();
  if (n < kSmallAngle) {
    // 2 atan(n / w) / n = 2 / w (1 - n^2 / (3 w^2)) + O(n^4)
    return (2.0 / w) * (1.0 - n * n / (3.0 * w * w)) * v;
  }
  return (2.0 * std::atan2(n, w) / n) * v;
}

Eigen::Matrix3d SO3d::Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Vector3d SO3d::Vee(const Eigen::Matrix3d& m) { return {m(2, 1), m(0, 2), m(1, 0)}; }

Eigen::Matrix3d SO3d::LeftJacobian(const Tangent& omega) {
  const double theta = omega.norm();
  const Eigen::Matrix3d W = Hat(omega);
  if (theta < kSmallAngle) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  const double theta2 = theta * theta;
  // 1 - cos(theta) = 2 sin^2(theta / 2): 1 - cos cancels and would lose ~1e-11 at 1e-5 rad.
  const double s_half = std::sin(0.5 * theta);
  return Eigen::Matrix3d::Identity() + 2.0 * s_half * s_half / theta2 * W +
         (theta - std::sin(theta)) / (theta2 * theta) * W * W;
}

Eigen::Matrix3d SO3d::LeftJacobianInverse(const Tangent& omega) {
  const double theta = omega.norm();
  const Eigen::Matrix3d W = Hat(omega);
  if (theta < kSmallAngle) return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 12.0;
  const double theta2 = theta * theta;
  // (1 + cos) / sin = cot(theta / 2); the half-angle form keeps its precision near pi, where
  // 1 + cos(theta) cancels.
  const double half = 0.5 * theta;
  const double c = 1.0 / theta2 - std::cos(half) / (2.0 * theta * std::sin(half));
  return Eigen::Matrix3d::Identity() - 0.5 * W + c * W * W;
}

Eigen::Matrix3d SO3d::RightJacobian(const Tangent& omega) { return LeftJacobian(-omega); }

Eigen::Matrix3d SO3d::RightJacobianInverse(const Tangent& omega) {
  return LeftJacobianInverse(-omega);
}

SO3d SO3d::operator*(const SO3d& other) const {
  // Renormalising keeps long chains of products on the manifold.
  return SO3d((q_ * other.q_).normalized(), kNormalised);
}

double SO3d::angle() const { return Log().norm(); }

SO3d SO3d::Interpolate(const SO3d& a, const SO3d& b, double alpha) {
  return a * Exp(alpha * (a.inverse() * b).Log());
}

}  // namespace mavis
