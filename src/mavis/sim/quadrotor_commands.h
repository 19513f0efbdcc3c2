#pragma once

// The command interfaces of the simulated quadrotor. Each is held until the next command
// arrives (after QuadrotorParams::command_latency_s). Body frame x forward, y left, z up; the
// heading frame is the body frame yawed to the horizontal plane.
//
// Toy-drone signs follow this body frame: roll > 0 banks right (accelerates along -y), pitch > 0
// lowers the nose (accelerates along +x), yaw_rate > 0 turns left (counter-clockwise seen from
// above), vertical_speed > 0 climbs. Mapping from the vendors' normalised commands:
//   AR.Drone AT*PCMD (roll, pitch, gaz, yaw):   (roll, -pitch, gaz, -yaw)
//   Parrot ARSDK PCMD (roll, pitch, yaw, gaz):  (roll, pitch, -yaw, gaz) / 100
//   ROS cmd_vel of ardrone_autonomy:            roll = -linear.y, pitch = linear.x,
//                                               yaw_rate = angular.z, vertical = linear.z

#include <memory>
#include <variant>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/sim/reference_trajectory.h"

namespace mavis::sim {

// Rotors stopped (disarmed). The state before take-off.
struct MotorsOffCommand {};

// Rotor speed set points, rad/s, clamped to [0, max_rotor_speed]: for tests and identification.
struct RotorSpeedCommand {
  Eigen::Vector4d rotor_speed_rad_s = Eigen::Vector4d::Zero();
};

// (a) AR.Drone / Bebop: each value in [-1, 1] (clamped, as the drones do), scaled by the
// QuadrotorLimits: tilt angles, yaw rate, climb (or descent) rate.
struct ToyDroneCommand {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw_rate = 0.0;
  double vertical_speed = 0.0;
};

// (b) Velocity in the heading frame, m/s, and yaw rate, rad/s, held by the onboard velocity loop.
struct VelocityCommand {
  Eigen::Vector3d v_heading = Eigen::Vector3d::Zero();
  double yaw_rate_rad_s = 0.0;
};

// (c) Attitude (ZYX Euler: yaw, then pitch, then roll) and collective thrust, for the ultralight
// flown by an off-board position loop. With yaw_is_rate the yaw angle is ignored and
// yaw_rate_rad_s is held instead.
struct AttitudeThrustCommand {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  bool yaw_is_rate = false;
  double thrust_n = 0.0;
};

// Fly a reference trajectory with the onboard position controller (feed-forward from flatness,
// PD on the position error). Trajectory time 0 is start_ns.
struct TrajectoryCommand {
  std::shared_ptr<const ReferenceTrajectory> reference = nullptr;
  Timestamp start_ns = 0;
};

using QuadrotorCommand = std::variant<MotorsOffCommand, RotorSpeedCommand, ToyDroneCommand,
                                      VelocityCommand, AttitudeThrustCommand, TrajectoryCommand>;

}  // namespace mavis::sim
