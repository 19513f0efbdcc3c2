#pragma once

// Ceres manifolds for rotations and rigid poses, with the right perturbation of so3.h/se3.h:
//   Plus(x, d) = x * Exp(d),   Minus(y, x) = Log(x^-1 y).
// So a tangent step d is expressed in the frame of x itself (the body frame for T_world_body),
// and covariances that Ceres reports for these blocks are in that frame too.
//
// Parameter block layouts (what a cost functor's double* points to):
//   SO3: 4 doubles, Eigen quaternion storage [qx, qy, qz, qw] (Eigen::Map<Eigen::Quaterniond>).
//   SE3: 7 doubles, [qx, qy, qz, qw, tx, ty, tz]; tangent [rho; phi] as in SE3d::Exp.
// A templated (AutoDiff) functor reads them with
//   Eigen::Map<const Eigen::Quaternion<T>> q(params);
//   Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(params + 4);
//
// Minus returns SO3d::Log, whose angle is in [0, pi]: Plus(x, Minus(y, x)) is y as a rotation,
// but may be -y as a quaternion when x and y lie in opposite hemispheres of S^3.

#include <array>

#include <ceres/manifold.h>

#include "mavis/geometry/se3.h"
#include "mavis/geometry/so3.h"

namespace mavis {

inline constexpr int kSO3ParameterSize = 4;
inline constexpr int kSE3ParameterSize = 7;

// Rotation manifold on a unit quaternion block (ambient 4, tangent 3).
class SO3Manifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kSO3ParameterSize; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  // Row-major 4x3: d Plus(x, d) / dd at d = 0.
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  // Row-major 3x4: d Minus(y, x) / dy at y = x.
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// Rigid-pose manifold on a [quaternion, translation] block (ambient 7, tangent 6).
class SE3Manifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kSE3ParameterSize; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  // Row-major 7x6.
  bool PlusJacobian(const double* x, double* jacobian) const override;
  // The solver calls this for every residual block; it skips the zero blocks of PlusJacobian.
  bool RightMultiplyByPlusJacobian(const double* x, int num_rows, const double* ambient_matrix,
                                   double* tangent_matrix) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  // Row-major 6x7.
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// Parameter-block conversions. The From* functions normalise the quaternion, so a block that
// drifted off the unit sphere still gives a valid rotation.
void SO3ToParameters(const SO3d& R, double* params);
SO3d SO3FromParameters(const double* params);
void SE3ToParameters(const SE3d& T, double* params);
std::array<double, kSE3ParameterSize> SE3ToParameters(const SE3d& T);
SE3d SE3FromParameters(const double* params);

}  // namespace mavis
