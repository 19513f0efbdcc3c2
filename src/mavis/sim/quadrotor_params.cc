#include "mavis/sim/quadrotor_params.h"

#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mavis/base/errors.h"
#include "mavis/sim/kinematic_state.h"

namespace mavis::sim {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}  // namespace

void QuadrotorParams::Check() const {
  MAVIS_CHECK_OPTION_GT(mass_kg, 0.0);
  MAVIS_CHECK_OPTION_GT(inertia_kg_m2.minCoeff(), 0.0);
  MAVIS_CHECK_OPTION_GT(arm_length_m, 0.0);
  MAVIS_CHECK_OPTION_GT(thrust_coefficient, 0.0);
  MAVIS_CHECK_OPTION_GT(torque_coefficient, 0.0);
  MAVIS_CHECK_OPTION_GE(min_rotor_speed_rad_s, 0.0);
  MAVIS_CHECK_OPTION_GT(max_rotor_speed_rad_s, min_rotor_speed_rad_s);
  MAVIS_CHECK_OPTION_GT(motor_time_constant_s, 0.0);
  MAVIS_CHECK_OPTION_GE(linear_drag_n_per_mps.minCoeff(), 0.0);
  MAVIS_CHECK_OPTION_GE(ground_friction, 0.0);
  MAVIS_CHECK_OPTION_GE(command_latency_s, 0.0);
  MAVIS_CHECK_OPTION_GT(gains.roll_pitch_bandwidth_rad_s, 0.0);
  MAVIS_CHECK_OPTION_GT(gains.yaw_bandwidth_rad_s, 0.0);
  MAVIS_CHECK_OPTION_GT(gains.damping, 0.0);
  MAVIS_CHECK_OPTION_GT(gains.vertical_speed_gain, 0.0);
  MAVIS_CHECK_OPTION_GT(gains.velocity_gain, 0.0);
  MAVIS_CHECK_OPTION_GT(gains.position_gain, 0.0);
  MAVIS_CHECK_OPTION_GT(gains.position_damping_gain, 0.0);
  // The pole placement needs a real third pole a = 1/tau - 2 zeta w > 0.
  const double max_bandwidth = 1.0 / (2.0 * gains.damping * motor_time_constant_s);
  MAVIS_CHECK_OPTION_LT(gains.roll_pitch_bandwidth_rad_s, max_bandwidth);
  MAVIS_CHECK_OPTION_LT(gains.yaw_bandwidth_rad_s, max_bandwidth);
  MAVIS_CHECK_OPTION_GT(limits.max_tilt_rad, 0.0);
  MAVIS_CHECK_OPTION_LT(limits.max_tilt_rad, 0.5 * std::numbers::pi);
  MAVIS_CHECK_OPTION_GT(limits.max_yaw_rate_rad_s, 0.0);
  MAVIS_CHECK_OPTION_GT(limits.max_climb_rate_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(limits.max_descent_rate_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(limits.max_horizontal_speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GE(limits.attitude_time_constant_s, 0.0);
  MAVIS_CHECK_OPTION_GE(limits.yaw_rate_time_constant_s, 0.0);
  if (MaxThrust() < 1.2 * HoverThrust(kStandardGravity)) {
    throw InvalidOptions(fmt::format(
        "invalid option: {} can lift {:.3f} N at full rotor speed, needs > 1.2 x its weight "
        "({:.3f} N): raise thrust_coefficient or max_rotor_speed_rad_s",
        name, MaxThrust(), HoverThrust(kStandardGravity)));
  }
}

double QuadrotorParams::HoverThrust(double gravity) const { return mass_kg * gravity; }

double QuadrotorParams::MaxThrust() const {
  return 4.0 * thrust_coefficient * max_rotor_speed_rad_s * max_rotor_speed_rad_s;
}

double QuadrotorParams::HoverRotorSpeed(double gravity) const {
  return std::sqrt(HoverThrust(gravity) / (4.0 * thrust_coefficient));
}

QuadrotorParams Ultralight50g() {
  QuadrotorParams p;
  p.name = "ultralight_50g";
  p.mass_kg = 0.050;
  p.inertia_kg_m2 = Eigen::Vector3d(3.0e-5, 3.0e-5, 5.0e-5);
  p.arm_length_m = 0.05;
  // Thrust-to-weight 2 at 2600 rad/s (~25k rpm, small brushed motors); hover ~1840 rad/s.
  p.thrust_coefficient = 3.63e-8;
  p.torque_coefficient = 0.006 * p.thrust_coefficient;
  p.max_rotor_speed_rad_s = 2600.0;
  p.min_rotor_speed_rad_s = 260.0;
  p.motor_time_constant_s = 0.03;
  p.linear_drag_n_per_mps = Eigen::Vector3d(0.010, 0.010, 0.015);
  p.ground_friction = 0.5;
  p.command_latency_s = 0.02;  // off-board control over a radio link
  p.gains.roll_pitch_bandwidth_rad_s = 12.0;
  p.gains.yaw_bandwidth_rad_s = 5.0;
  p.limits.max_tilt_rad = 20.0 * kDeg;
  p.limits.max_yaw_rate_rad_s = 2.0;
  p.limits.max_climb_rate_mps = 1.0;
  p.limits.max_descent_rate_mps = 1.0;
  p.limits.max_horizontal_speed_mps = 2.0;
  return p;
}

QuadrotorParams ArDrone2() {
  QuadrotorParams p;
  p.name = "ardrone2";
  p.mass_kg = 0.420;  // with the indoor hull (0.380 kg with the outdoor hull)
  p.inertia_kg_m2 = Eigen::Vector3d(2.2e-3, 2.9e-3, 4.8e-3);
  p.arm_length_m = 0.18;
  // Geared 8" rotors: ~495 rad/s at full speed, thrust-to-weight 2.2; hover ~334 rad/s.
  p.thrust_coefficient = 9.25e-6;
  p.torque_coefficient = 0.016 * p.thrust_coefficient;
  p.max_rotor_speed_rad_s = 495.0;
  p.min_rotor_speed_rad_s = 120.0;
  p.motor_time_constant_s = 0.015;
  // tum_ardrone's identified model (thesis notes 2.4, Drone_Param.h): x'' = c1 (c2 f_x - x')
  // with c1 = 0.58 1/s is linear drag D = c1 m; c2 = 17.8 m/s is close to g / c1 = 16.9.
  p.linear_drag_n_per_mps = Eigen::Vector3d(0.58 * 0.420, 0.58 * 0.420, 0.30);
  p.ground_friction = 0.5;
  p.command_latency_s = 0.100;  // the thesis' assumed control delay
  // An attitude loop of ~0.1 s lag reproduces phi' = c3 (c4 u - phi) with c3 = 10 1/s; the
  // yaw-rate loop of ~0.1 s reproduces psi'' = c5 (c6 u - psi') with c5 = 10 1/s.
  p.gains.roll_pitch_bandwidth_rad_s = 28.0;
  p.gains.yaw_bandwidth_rad_s = 8.0;
  p.gains.vertical_speed_gain = 1.4;          // c7
  p.limits.max_tilt_rad = 35.0 * kDeg;        // c4 = 35 deg per unit command
  p.limits.max_yaw_rate_rad_s = 25.0 * kDeg;  // c6 = 25 deg/s per unit command
  p.limits.max_climb_rate_mps = 1.0;          // c8 = 1 m/s per unit command
  p.limits.max_descent_rate_mps = 2.0;        // the model doubles c8 for descents
  p.limits.max_horizontal_speed_mps = 5.0;
  return p;
}

QuadrotorParams Bebop2() {
  QuadrotorParams p;
  p.name = "bebop2";
  p.mass_kg = 0.500;
  p.inertia_kg_m2 = Eigen::Vector3d(1.9e-3, 2.5e-3, 3.7e-3);
  p.arm_length_m = 0.13;
  // Direct-drive 6" rotors: ~1257 rad/s (12k rpm) at full speed, thrust-to-weight 3.
  p.thrust_coefficient = 2.33e-6;
  p.torque_coefficient = 0.012 * p.thrust_coefficient;
  p.max_rotor_speed_rad_s = 1257.0;
  p.min_rotor_speed_rad_s = 150.0;
  p.motor_time_constant_s = 0.025;
  p.linear_drag_n_per_mps = Eigen::Vector3d(0.20, 0.20, 0.25);
  p.ground_friction = 0.5;
  p.command_latency_s = 0.080;  // WiFi link
  p.gains.roll_pitch_bandwidth_rad_s = 16.0;
  p.gains.yaw_bandwidth_rad_s = 6.0;
  p.limits.max_tilt_rad = 20.0 * kDeg;
  p.limits.max_yaw_rate_rad_s = 100.0 * kDeg;
  p.limits.max_climb_rate_mps = 1.0;
  p.limits.max_descent_rate_mps = 1.0;
  p.limits.max_horizontal_speed_mps = 5.0;
  return p;
}

std::vector<std::string> QuadrotorPresetNames() { return {"ultralight_50g", "ardrone2", "bebop2"}; }

QuadrotorParams QuadrotorPreset(std::string_view name) {
  if (name == "ultralight_50g") return Ultralight50g();
  if (name == "ardrone2") return ArDrone2();
  if (name == "bebop2") return Bebop2();
  throw InvalidOptions(fmt::format("unknown quadrotor preset '{}', expected one of: {}", name,
                                   fmt::join(QuadrotorPresetNames(), ", ")));
}

}  // namespace mavis::sim
