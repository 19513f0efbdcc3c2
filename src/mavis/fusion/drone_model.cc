#include "mavis/fusion/drone_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::fusion {

namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
}  // namespace

void DroneModelParams::Check() const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  MAVIS_CHECK_OPTION_GT(c1, 0.0);
  MAVIS_CHECK_OPTION_GT(c2, 0.0);
  MAVIS_CHECK_OPTION_GT(c3, 0.0);
  MAVIS_CHECK_OPTION_GT(c4, 0.0);
  MAVIS_CHECK_OPTION_LT(c4, std::numbers::pi / 2.0);
  MAVIS_CHECK_OPTION_GT(c5, 0.0);
  MAVIS_CHECK_OPTION_GT(c6, 0.0);
  MAVIS_CHECK_OPTION_GT(c7, 0.0);
  MAVIS_CHECK_OPTION_GT(c8, 0.0);
  MAVIS_CHECK_OPTION_LT(c1, kInf);
  MAVIS_CHECK_OPTION_LT(c2, kInf);
  MAVIS_CHECK_OPTION_LT(c3, kInf);
  MAVIS_CHECK_OPTION_LT(c5, kInf);
  MAVIS_CHECK_OPTION_LT(c6, kInf);
  MAVIS_CHECK_OPTION_LT(c7, kInf);
  MAVIS_CHECK_OPTION_LT(c8, kInf);
  MAVIS_CHECK_OPTION_GT(max_tilt_command, 0.0);
  MAVIS_CHECK_OPTION_LE(max_tilt_command, 1.0);
  MAVIS_CHECK_OPTION_GE(command_delay_s, 0.0);
  MAVIS_CHECK_OPTION_LT(command_delay_s, 10.0);
}

DroneModelParams ArDrone2DroneModel() { return DroneModelParams{}; }

DroneModelParams ArDrone2ReconfigureDroneModel() {
  DroneModelParams p;
  p.c1 = 0.58;
  p.c2 = 17.5;
  p.c3 = 7.0;
  p.c4 = 24.0 * kDegToRad;
  p.c5 = 25.0;
  p.c6 = 90.0 * kDegToRad;
  p.c7 = 0.8;
  p.c8 = 0.6;
  return p;
}

DroneCommand ClipCommand(const DroneCommand& u, const DroneModelParams& params) {
  const auto unit = [](double v) { return std::isfinite(v) ? std::clamp(v, -1.0, 1.0) : 0.0; };
  const double tilt = params.max_tilt_command;
  return {.roll = std::clamp(unit(u.roll), -tilt, tilt),
          .pitch = std::clamp(unit(u.pitch), -tilt, tilt),
          .yaw_rate = unit(u.yaw_rate),
          .gaz = unit(u.gaz)};
}

DroneModelState DroneModelDerivative(const DroneModelState& x, const DroneCommand& command,
                                     const DroneModelParams& c) {
  const DroneCommand u = ClipCommand(command, c);
  const double cr = std::cos(x(6)), sr = std::sin(x(6));
  const double sp = std::sin(x(7));
  const double cy = std::cos(x(8)), sy = std::sin(x(8));
  const double fx = cy * sp * cr + sy * sr;
  const double fy = sy * sp * cr - cy * sr;
  const double gaz = u.gaz < 0.0 ? 2.0 * u.gaz : u.gaz;
  DroneModelState d;
  d.head<3>() = x.segment<3>(3);
  d(3) = c.c1 * (c.c2 * fx - x(3));
  d(4) = c.c1 * (c.c2 * fy - x(4));
  d(5) = c.c7 * (c.c8 * gaz - x(5));
  d(6) = c.c3 * (c.c4 * u.roll - x(6));
  d(7) = c.c3 * (c.c4 * u.pitch - x(7));
  d(8) = x(9);
  d(9) = c.c5 * (c.c6 * u.yaw_rate - x(9));
  return d;
}

DroneModelJacobian DroneModelStateJacobian(const DroneModelState& x, const DroneModelParams& c) {
  const double cr = std::cos(x(6)), sr = std::sin(x(6));
  const double cp = std::cos(x(7)), sp = std::sin(x(7));
  const double cy = std::cos(x(8)), sy = std::sin(x(8));
  DroneModelJacobian A = DroneModelJacobian::Zero();
  A.block<3, 3>(0, 3).setIdentity();
  A(3, 3) = -c.c1;
  A(4, 4) = -c.c1;
  A(5, 5) = -c.c7;
  const double k = c.c1 * c.c2;
  A(3, 6) = k * (-cy * sp * sr + sy * cr);
  A(3, 7) = k * (cy * cp * cr);
  A(3, 8) = k * (-sy * sp * cr + cy * sr);
  A(4, 6) = k * (-sy * sp * sr - cy * cr);
  A(4, 7) = k * (sy * cp * cr);
  A(4, 8) = k * (cy * sp * cr + sy * sr);
  A(6, 6) = -c.c3;
  A(7, 7) = -c.c3;
  A(8, 9) = 1.0;
  A(9, 9) = -c.c5;
  return A;
}

double SteadySpeedPerTiltCommand(const DroneModelParams& params) { return params.c2 * params.c4; }

SO3d RotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad) {
  return SO3d::RotZ(yaw_rad) * SO3d::RotY(pitch_rad) * SO3d::RotX(roll_rad);
}

Eigen::Vector3d RollPitchYawOf(const SO3d& R_world_body) {
  const Eigen::Matrix3d R = R_world_body.matrix();
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

}  // namespace mavis::fusion
