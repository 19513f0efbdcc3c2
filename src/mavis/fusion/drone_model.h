#pragma once

// The identified first-order model of a toy quadrotor flown through its normalised command
// interface (tum_ardrone's c1..c8, thesis-notes 2.4), written in the mavis frames (world z up,
// body x forward, y left, z up; R_world_body = Rz(yaw) Ry(pitch) Rx(roll)) and SI units:
//
//   roll'  = c3 (c4 u_roll  - roll),      pitch' = c3 (c4 u_pitch - pitch)
//   yaw'   = r,                           r'     = c5 (c6 u_yaw - r)
//   vx'    = c1 (c2 f_x - vx),            vy'    = c1 (c2 f_y - vy)
//   vz'    = c7 (c8 g(u_gaz) - vz),       g(u) = 2u for u < 0 (descent is twice as fast), else u
//   (f_x, f_y) = horizontal part of the body z axis R e_z:
//     f_x = cos(yaw) sin(pitch) cos(roll) + sin(yaw) sin(roll)
//     f_y = sin(yaw) sin(pitch) cos(roll) - cos(yaw) sin(roll)
//
// tum_ardrone writes f in its own frame (x right, y forward, clockwise yaw, AR.Drone command
// signs); with the command signs of our toy-drone interface (roll > 0 accelerates along -y,
// pitch > 0 along +x, yaw_rate > 0 turns left, gaz > 0 climbs) the same physics reads as above.
// Units: c1, c3, c5, c7 in 1/s; c2 and c8 in m/s per unit command; c4 in rad and c6 in rad/s per
// unit command (tum_ardrone's degrees converted). Commands are clipped to [-1, 1], roll and
// pitch further to +-max_tilt_command (0.5 in tum_ardrone).

#include <Eigen/Core>

#include "mavis/geometry/so3.h"

namespace mavis::fusion {

// A normalised toy-drone command, each value in [-1, 1] (the sim's ToyDroneCommand signs).
struct DroneCommand {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw_rate = 0.0;
  double gaz = 0.0;  // vertical speed command
};

struct DroneModelParams {
  double c1 = 0.58;  // 1/s: horizontal velocity response
  double c2 = 17.8;  // m/s: terminal horizontal speed per unit of horizontal thrust direction
  double c3 = 10.0;  // 1/s: roll/pitch response
  double c4 = 0.6108652381980153;  // rad per unit roll/pitch command (35 deg)
  double c5 = 10.0;                // 1/s: yaw-rate response
  double c6 = 0.4363323129985824;  // rad/s per unit yaw-rate command (25 deg/s)
  double c7 = 1.4;                 // 1/s: vertical speed response
  double c8 = 1.0;                 // m/s per unit gaz command (climb)
  double max_tilt_command = 0.5;   // roll/pitch commands clipped to this in the model
  // Time from sending a command to its effect (link + onboard), s. The thesis' control delay.
  double command_delay_s = 0.100;

  void Check() const;  // throws InvalidOptions naming the field
};

// tum_ardrone's Drone_Param.h constants (the thesis code): 0.58, 17.8, 10, 35 deg, 10, 25 deg/s,
// 1.4, 1.0. The mavis `ardrone2` simulator preset is shaped to these.
DroneModelParams ArDrone2DroneModel();
// tum_ardrone's dynamic-reconfigure defaults: 0.58, 17.5, 7, 24 deg, 25, 90 deg/s, 0.8, 0.6.
DroneModelParams ArDrone2ReconfigureDroneModel();

// State of the model: p (3), v (3), roll, pitch, yaw, yaw rate.
using DroneModelState = Eigen::Matrix<double, 10, 1>;
using DroneModelJacobian = Eigen::Matrix<double, 10, 10>;

// Command after the model's clipping.
DroneCommand ClipCommand(const DroneCommand& u, const DroneModelParams& params);
// Time derivative of the state; the command is clipped inside.
DroneModelState DroneModelDerivative(const DroneModelState& x, const DroneCommand& u,
                                     const DroneModelParams& params);
// d(derivative)/d(state) at x (analytic).
DroneModelJacobian DroneModelStateJacobian(const DroneModelState& x,
                                           const DroneModelParams& params);
// Steady-state horizontal speed per unit of tilt command (c2 c4): the velocity feed-forward of
// a controller on this model is 1 / this.
double SteadySpeedPerTiltCommand(const DroneModelParams& params);

// ZYX Euler angles of the mavis convention, R = Rz(yaw) Ry(pitch) Rx(roll).
SO3d RotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad);
Eigen::Vector3d RollPitchYawOf(const SO3d& R_world_body);
// Angle wrapped to (-pi, pi].
double WrapAngle(double angle_rad);

}  // namespace mavis::fusion
