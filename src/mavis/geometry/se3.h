#pragma once

// SE3d: rigid transforms T_a_b = (R_a_b, t_a_b) with p_a = R_a_b p_b + t_a_b.
//
// Tangent ordering is [rho; phi] (translation part first, as in Sophus and Ceres' products),
// Exp([rho; phi]) = (Exp(phi), Jl(phi) rho). Perturbations are on the right, T * Exp(delta),
// unless a function says otherwise.

#include <Eigen/Core>

#include "mavis/geometry/so3.h"

namespace mavis {

class SE3d {
 public:
  using Tangent = Eigen::Matrix<double, 6, 1>;
  using Matrix6d = Eigen::Matrix<double, 6, 6>;

  SE3d() = default;  // identity
  SE3d(const SO3d& rotation, const Eigen::Vector3d& translation)
      : rotation_(rotation), translation_(translation) {}
  SE3d(const Eigen::Quaterniond& q, const Eigen::Vector3d& translation)
      : rotation_(q), translation_(translation) {}
  // From a 4x4 (or the top 3x4 of a) homogeneous matrix; the rotation is re-orthonormalised.
  static SE3d FromMatrix(const Eigen::Matrix4d& T);
  static SE3d FromMatrix3x4(const Eigen::Matrix<double, 3, 4>& T);

  static SE3d Exp(const Tangent& xi);
  Tangent Log() const;
  static Eigen::Matrix4d Hat(const Tangent& xi);
  static Tangent Vee(const Eigen::Matrix4d& m);

  // Adj(T) with T Exp(xi) T^-1 = Exp(Adj(T) xi): [[R, [t]x R], [0, R]].
  Matrix6d Adjoint() const;
  // Exp(xi + d) = Exp(Jl(xi) d) Exp(xi) = Exp(xi) Exp(Jr(xi) d) to first order.
  static Matrix6d LeftJacobian(const Tangent& xi);
  static Matrix6d LeftJacobianInverse(const Tangent& xi);
  static Matrix6d RightJacobian(const Tangent& xi);
  static Matrix6d RightJacobianInverse(const Tangent& xi);

  SE3d inverse() const;
  SE3d operator*(const SE3d& other) const {
    return {rotation_ * other.rotation_, rotation_ * other.translation_ + translation_};
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return rotation_ * p + translation_; }

  const SO3d& rotation() const { return rotation_; }
  SO3d& rotation() { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }
  Eigen::Vector3d& translation() { return translation_; }
  Eigen::Matrix4d matrix() const;
  Eigen::Matrix<double, 3, 4> matrix3x4() const;

  // Geodesic interpolation on SE(3): a * Exp(alpha * Log(a^-1 b)).
  static SE3d Interpolate(const SE3d& a, const SE3d& b, double alpha);

 private:
  SO3d rotation_;
  Eigen::Vector3d translation_ = Eigen::Vector3d::Zero();
};

}  // namespace mavis
