#include "mavis/sim/flatness.h"

#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::sim {

namespace {

// d/dt (u / |u|) for u with derivative du.
Eigen::Vector3d NormalizedDerivative(const Eigen::Vector3d& u, const Eigen::Vector3d& du) {
  const double n = u.norm();
  const Eigen::Vector3d unit = u / n;
  return (du - unit * unit.dot(du)) / n;
}

}  // namespace

SO3d AttitudeFromThrustAndYaw(const Eigen::Vector3d& thrust_direction_world, double yaw_rad) {
  const Eigen::Vector3d z_b = thrust_direction_world.normalized();
  const Eigen::Vector3d x_c(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  const Eigen::Vector3d u = z_b.cross(x_c);
  MAVIS_CHECK(u.norm() > 1e-6, "thrust direction ({}, {}, {}) is parallel to the heading", z_b.x(),
              z_b.y(), z_b.z());
  const Eigen::Vector3d y_b = u.normalized();
  const Eigen::Vector3d x_b = y_b.cross(z_b);
  Eigen::Matrix3d R;
  R << x_b, y_b, z_b;
  return SO3d::FromMatrix(R);
}

double HeadingOf(const SO3d& R_world_body) {
  const Eigen::Matrix3d R = R_world_body.matrix();
  const Eigen::Vector3d x_b = R.col(0);
  const Eigen::Vector3d z_b = R.col(2);
  MAVIS_CHECK(std::abs(z_b.z()) > 1e-6, "body z axis is horizontal: no heading");
  const Eigen::Vector3d x_c = x_b - (x_b.z() / z_b.z()) * z_b;
  return std::atan2(x_c.y(), x_c.x());
}

KinematicState StateFromFlatOutput(const FlatOutput& ref, Timestamp t_ns, double gravity) {
  const Eigen::Vector3d thrust = ref.a_world + Eigen::Vector3d(0.0, 0.0, gravity);
  MAVIS_CHECK(thrust.norm() > 1e-3, "reference asks for free fall (|a + g| = {})", thrust.norm());
  MAVIS_CHECK(thrust.z() > 0.0, "reference asks for a thrust pointing down");

  // R = [x_b y_b z_b] and its time derivative, column by column; omega = vee(R^T dR/dt).
  const Eigen::Vector3d z_b = thrust.normalized();
  const Eigen::Vector3d dz_b = NormalizedDerivative(thrust, ref.jerk_world);
  const double c = std::cos(ref.yaw_rad);
  const double s = std::sin(ref.yaw_rad);
  const Eigen::Vector3d x_c(c, s, 0.0);
  const Eigen::Vector3d dx_c = ref.yaw_rate_rad_s * Eigen::Vector3d(-s, c, 0.0);
  const Eigen::Vector3d u = z_b.cross(x_c);
  MAVIS_CHECK(u.norm() > 1e-6, "reference tilts the body z axis into the horizontal plane");
  const Eigen::Vector3d du = dz_b.cross(x_c) + z_b.cross(dx_c);
  const Eigen::Vector3d y_b = u.normalized();
  const Eigen::Vector3d dy_b = NormalizedDerivative(u, du);
  const Eigen::Vector3d x_b = y_b.cross(z_b);
  const Eigen::Vector3d dx_b = dy_b.cross(z_b) + y_b.cross(dz_b);

  Eigen::Matrix3d R;
  R << x_b, y_b, z_b;
  KinematicState state;
  state.t_ns = t_ns;
  state.T_world_body = SE3d(SO3d::FromMatrix(R), ref.p_world);
  state.v_world = ref.v_world;
  state.a_world = ref.a_world;
  state.omega_body = Eigen::Vector3d(z_b.dot(dy_b), x_b.dot(dz_b), y_b.dot(dx_b));
  return state;
}

KinematicState StateFromTrajectory(const ReferenceTrajectory& trajectory, double t_s,
                                   Timestamp t_ns, double gravity) {
  constexpr double kStep = 1e-3;  // s
  KinematicState state = StateFromFlatOutput(trajectory.Evaluate(t_s), t_ns, gravity);
  const KinematicState before = StateFromFlatOutput(trajectory.Evaluate(t_s - kStep), 0, gravity);
  const KinematicState after = StateFromFlatOutput(trajectory.Evaluate(t_s + kStep), 0, gravity);
  state.alpha_body = (after.omega_body - before.omega_body) / (2.0 * kStep);
  return state;
}

}  // namespace mavis::sim
