#include "mavis/geometry/manifolds.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mavis {

namespace {

template <int Rows, int Cols>
using RowMajorMap = Eigen::Map<Eigen::Matrix<double, Rows, Cols, Eigen::RowMajor>>;

// d(q * Exp(d))/dd at d = 0, rows in [x, y, z, w] storage order. Exp(d) = [1, d/2] to first
// order, so this is half the right-multiplication matrix of q restricted to the vector part.
Eigen::Matrix<double, 4, 3> QuaternionPlusJacobian(const Eigen::Quaterniond& q) {
  Eigen::Matrix<double, 4, 3> J;
  J.topRows<3>() = 0.5 * (q.w() * Eigen::Matrix3d::Identity() + SO3d::Hat(q.vec()));
  J.bottomRows<1>() = -0.5 * q.vec().transpose();
  return J;
}

// d Log(q^-1 y)/dy at y = q. Near the identity Log(z) = 2 vec(z), and vec(q^-1 y) is linear in
// y; its derivative along y = q (the radial direction) vanishes, so normalising y changes nothing.
Eigen::Matrix<double, 3, 4> QuaternionMinusJacobian(const Eigen::Quaterniond& q) {
  Eigen::Matrix<double, 3, 4> J;
  J.leftCols<3>() = 2.0 * (q.w() * Eigen::Matrix3d::Identity() - SO3d::Hat(q.vec()));
  J.rightCols<1>() = -2.0 * q.vec();
  return J;
}

}  // namespace

void SO3ToParameters(const SO3d& R, double* params) {
  Eigen::Map<Eigen::Quaterniond> q(params);
  q = R.quaternion();
}

SO3d SO3FromParameters(const double* params) {
  return SO3d(Eigen::Quaterniond(Eigen::Map<const Eigen::Quaterniond>(params)));
}

void SE3ToParameters(const SE3d& T, double* params) {
  SO3ToParameters(T.rotation(), params);
  Eigen::Map<Eigen::Vector3d>(params + 4) = T.translation();
}

std::array<double, kSE3ParameterSize> SE3ToParameters(const SE3d& T) {
  std::array<double, kSE3ParameterSize> params{};
  SE3ToParameters(T, params.data());
  return params;
}

SE3d SE3FromParameters(const double* params) {
  return {SO3FromParameters(params), Eigen::Map<const Eigen::Vector3d>(params + 4)};
}

bool SO3Manifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const SO3d R = SO3FromParameters(x) * SO3d::Exp(Eigen::Map<const Eigen::Vector3d>(delta));
  SO3ToParameters(R, x_plus_delta);
  return true;
}

bool SO3Manifold::PlusJacobian(const double* x, double* jacobian) const {
  RowMajorMap<4, 3> J(jacobian);
  J = QuaternionPlusJacobian(Eigen::Map<const Eigen::Quaterniond>(x));
  return true;
}

bool SO3Manifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<Eigen::Vector3d> out(y_minus_x);
  out = (SO3FromParameters(x).inverse() * SO3FromParameters(y)).Log();
  return true;
}

bool SO3Manifold::MinusJacobian(const double* x, double* jacobian) const {
  RowMajorMap<3, 4> J(jacobian);
  J = QuaternionMinusJacobian(Eigen::Map<const Eigen::Quaterniond>(x));
  return true;
}

bool SE3Manifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const SE3d T = SE3FromParameters(x) * SE3d::Exp(Eigen::Map<const SE3d::Tangent>(delta));
  SE3ToParameters(T, x_plus_delta);
  return true;
}

// x * Exp([rho; phi]) = (R Exp(phi), t + R Jl(phi) rho): to first order the translation moves by
// R rho and the rotation by phi alone.
bool SE3Manifold::PlusJacobian(const double* x, double* jacobian) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  RowMajorMap<7, 6> J(jacobian);
  J.setZero();
  J.block<4, 3>(0, 3) = QuaternionPlusJacobian(q);
  J.block<3, 3>(4, 0) = q.toRotationMatrix();
  return true;
}

bool SE3Manifold::RightMultiplyByPlusJacobian(const double* x, const int num_rows,
                                              const double* ambient_matrix,
                                              double* tangent_matrix) const {
  using AmbientRows = Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>;
  using TangentRows = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;
  const Eigen::Map<const AmbientRows> A(ambient_matrix, num_rows, 7);
  Eigen::Map<TangentRows> out(tangent_matrix, num_rows, 6);
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  out.leftCols<3>() = A.rightCols<3>() * q.toRotationMatrix();
  out.rightCols<3>() = A.leftCols<4>() * QuaternionPlusJacobian(q);
  return true;
}

bool SE3Manifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<SE3d::Tangent> out(y_minus_x);
  out = (SE3FromParameters(x).inverse() * SE3FromParameters(y)).Log();
  return true;
}

// Log(x^-1 y) = [Jl^-1(phi) R^T (t_y - t_x); phi]; Jl^-1 = I + O(phi) and phi = O(y - x), so the
// translation rows are R^T to first order.
bool SE3Manifold::MinusJacobian(const double* x, double* jacobian) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  RowMajorMap<6, 7> J(jacobian);
  J.setZero();
  J.block<3, 3>(0, 4) = q.toRotationMatrix().transpose();
  J.block<3, 4>(3, 0) = QuaternionMinusJacobian(q);
  return true;
}

}  // namespace mavis
