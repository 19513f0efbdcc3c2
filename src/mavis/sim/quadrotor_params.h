#pragma once

// Physical and onboard-controller parameters of a quadrotor in X configuration, with presets for
// the platforms of the thesis: a 50 g ultralight with a downward camera and sonar (ch. 3), the
// Parrot AR.Drone 2.0 (ch. 4) and the Parrot Bebop 2 (ch. 6). docs/sim_vehicles.md lists the
// values and where they come from. Body frame x forward, y left, z up; SI units.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace mavis::sim {

// The onboard attitude loop is PD on the SO(3) error, tuned by pole placement against the motor
// lag tau: the closed loop tau s^3 + s^2 + kd s + kp has poles (s + a)(s^2 + 2 zeta w s + w^2)
// with a = 1/tau - 2 zeta w, so the gains follow from a bandwidth w and damping zeta per axis.
struct QuadrotorGains {
  double roll_pitch_bandwidth_rad_s = 12.0;
  double yaw_bandwidth_rad_s = 4.0;
  double damping = 0.7;
  double vertical_speed_gain = 3.0;    // 1/s: vertical speed error -> vertical acceleration
  double velocity_gain = 2.0;          // 1/s: horizontal velocity error -> acceleration
  double position_gain = 4.0;          // 1/s^2: trajectory mode, position error -> acceleration
  double position_damping_gain = 3.0;  // 1/s: trajectory mode, velocity error -> acceleration
};

// Limits of the command interfaces (what a normalised toy-drone command of 1 means).
struct QuadrotorLimits {
  double max_tilt_rad = 0.35;             // roll/pitch at a command of 1; cap of every mode
  double max_yaw_rate_rad_s = 1.75;       // at a command of 1
  double max_climb_rate_mps = 1.0;        // at a vertical-speed command of +1
  double max_descent_rate_mps = 1.0;      // at -1
  double max_horizontal_speed_mps = 3.0;  // velocity mode
  // First-order responses of the toy-drone interface (the identified model of the onboard
  // autopilot: phi' = (u phi_max - phi) / tau); 0 = the attitude loop alone.
  double attitude_time_constant_s = 0.0;
  double yaw_rate_time_constant_s = 0.0;
};

struct QuadrotorParams {
  std::string name = "custom";
  double mass_kg = 0.5;
  Eigen::Vector3d inertia_kg_m2 = Eigen::Vector3d(2.5e-3, 2.5e-3, 4.5e-3);  // diagonal
  double arm_length_m = 0.12;                                               // centre to rotor axis
  double thrust_coefficient = 3.0e-6;  // N/(rad/s)^2: T_i = k_f w_i^2
  double torque_coefficient = 4.5e-8;  // N m/(rad/s)^2: rotor drag torque k_m w_i^2
  double max_rotor_speed_rad_s = 1200.0;
  double min_rotor_speed_rad_s = 100.0;  // idle while armed
  double motor_time_constant_s = 0.04;   // first-order rotor speed response
  // Linear aerodynamic drag in body axes, N/(m/s): F_body = -D v_body.
  Eigen::Vector3d linear_drag_n_per_mps = Eigen::Vector3d(0.1, 0.1, 0.2);
  double ground_friction = 0.5;    // Coulomb coefficient of the feet on the floor
  double command_latency_s = 0.0;  // link + onboard delay before a command takes effect
  QuadrotorGains gains = {};
  QuadrotorLimits limits = {};

  void Check() const;

  double HoverThrust(double gravity) const;      // N
  double MaxThrust() const;                      // N, all rotors at full speed
  double HoverRotorSpeed(double gravity) const;  // rad/s
};

// ~50 g micro quadrotor with downward camera and sonar (thesis ch. 3; the NUS micro quadrotor
// of Phang et al. is < 40 g without them). Crazyflie-like 46 mm arms scaled up slightly.
QuadrotorParams Ultralight50g();
// Parrot AR.Drone 2.0 with the indoor hull (420 g), its autopilot shaped to the identified
// command model of tum_ardrone used in the thesis (c1..c8 of Drone_Param.h).
QuadrotorParams ArDrone2();
// Parrot Bebop 2 (500 g).
QuadrotorParams Bebop2();

// "ultralight_50g", "ardrone2", "bebop2"; throws InvalidOptions naming the known presets.
QuadrotorParams QuadrotorPreset(std::string_view name);
std::vector<std::string> QuadrotorPresetNames();

}  // namespace mavis::sim
