#pragma once

// SO3d: rotations in 3D, stored as a unit quaternion (Eigen's w-last storage).
//
// Conventions (docs/conventions.md): R_a_b rotates vectors from frame b into frame a. The tangent
// vector omega is an axis-angle vector; Exp(omega) = I + sin|w|/|w| [w]x + (1-cos|w|)/|w|^2 [w]x^2.
// Perturbations are on the right, R * Exp(delta), unless a function says otherwise; this is the
// convention of the Ceres manifolds in geometry/manifolds.h.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mavis {

class SO3d {
 public:
  using Tangent = Eigen::Vector3d;

  SO3d() = default;  // identity
  // Normalises q; q and -q give the same rotation.
  explicit SO3d(const Eigen::Quaterniond& q);
  // Projects a nearly orthonormal matrix onto SO(3) (via its quaternion).
  static SO3d FromMatrix(const Eigen::Matrix3d& R);
  static SO3d RotX(double angle_rad);
  static SO3d RotY(double angle_rad);
  static SO3d RotZ(double angle_rad);

  static SO3d Exp(const Tangent& omega);
  // Returns the axis-angle vector with angle in [0, pi].
  Tangent Log() const;

  static Eigen::Matrix3d Hat(const Eigen::Vector3d& v);
  static Eigen::Vector3d Vee(const Eigen::Matrix3d& m);

  // Adj(R) = R: R Exp(w) R^-1 = Exp(R w).
  Eigen::Matrix3d Adjoint() const { return matrix(); }

  // Left and right Jacobians of Exp and their inverses:
  //   Exp(w + d) = Exp(Jl(w) d) Exp(w) = Exp(w) Exp(Jr(w) d) to first order; Jr(w) = Jl(-w).
  static Eigen::Matrix3d LeftJacobian(const Tangent& omega);
  static Eigen::Matrix3d LeftJacobianInverse(const Tangent& omega);
  static Eigen::Matrix3d RightJacobian(const Tangent& omega);
  static Eigen::Matrix3d RightJacobianInverse(const Tangent& omega);

  SO3d inverse() const { return SO3d(q_.conjugate(), kNormalised); }
  SO3d operator*(const SO3d& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return q_ * p; }

  Eigen::Matrix3d matrix() const { return q_.toRotationMatrix(); }
  const Eigen::Quaterniond& quaternion() const { return q_; }
  // Rotation angle in [0, pi], rad.
  double angle() const;

  // Geodesic interpolation: alpha = 0 gives a, 1 gives b.
  static SO3d Interpolate(const SO3d& a, const SO3d& b, double alpha);

 private:
  struct NormalisedTag {};
  static constexpr NormalisedTag kNormalised{};
  SO3d(const Eigen::Quaterniond& q, NormalisedTag) : q_(q) {}

  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
};

}  // namespace mavis
