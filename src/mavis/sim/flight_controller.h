#pragma once

// FlightController: the onboard autopilot of the simulated quadrotor. It turns the active command
// (quadrotor_commands.h) and the true state into rotor speed set points, once per physics step.
//
// Structure (cascaded, as on PX4 or the Parrot autopilots):
//   velocity / vertical-speed / position loops -> thrust vector -> desired attitude R_d
//   attitude loop: omega_d = Kp/Kd (.) Log(R^T R_d) + feed-forward rate   (PD on SO(3))
//   rate loop:     tau = J (Kd (.) (omega_d - omega)) + omega x J omega
//   mixer:         (thrust, tau) -> rotor speeds, with saturation (rotor_mixer.h)
// Kp, Kd per axis from the pole placement of QuadrotorGains against the motor lag.

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/so3.h"
#include "mavis/sim/quadrotor_commands.h"
#include "mavis/sim/quadrotor_params.h"
#include "mavis/sim/rotor_mixer.h"

namespace mavis::sim {

// The rigid-body state the controller (and the dynamics) work on.
struct QuadrotorState {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  SO3d R_world_body;
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();
  Eigen::Vector4d rotor_speed_rad_s = Eigen::Vector4d::Zero();
};

class FlightController {
 public:
  FlightController(const QuadrotorParams& params, double gravity);

  // Rotor speed set points for the next step of dt_s at time t_ns.
  Eigen::Vector4d Update(const QuadrotorCommand& command, const QuadrotorState& state,
                         Timestamp t_ns, double dt_s);

  // Attitude-loop gains (per body axis): rate command = kp/kd * error, torque = J kd * rate error.
  const Eigen::Vector3d& kp() const { return kp_; }
  const Eigen::Vector3d& kd() const { return kd_; }

 private:
  Eigen::Vector4d Attitude(const QuadrotorState& state, const SO3d& R_d,
                           const Eigen::Vector3d& omega_ff_body, double thrust_n) const;
  Eigen::Vector4d ToyDrone(const ToyDroneCommand& command, const QuadrotorState& state,
                           double dt_s);
  Eigen::Vector4d Velocity(const VelocityCommand& command, const QuadrotorState& state) const;
  Eigen::Vector4d Track(const TrajectoryCommand& command, const QuadrotorState& state,
                        Timestamp t_ns) const;
  // Thrust vector (N, world) -> desired attitude with the current yaw, tilt-limited; thrust
  // along the current body z.
  Eigen::Vector4d FlyThrustVector(const Eigen::Vector3d& force_world, double yaw_rad,
                                  const Eigen::Vector3d& omega_ff_body,
                                  const QuadrotorState& state) const;
  Eigen::Vector3d DragWorld(const QuadrotorState& state) const;

  QuadrotorParams params_;
  double gravity_ = 0.0;
  RotorMixer mixer_;
  Eigen::Vector3d kp_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d kd_ = Eigen::Vector3d::Zero();
  // Toy-drone first-order command responses.
  double roll_filtered_ = 0.0;
  double pitch_filtered_ = 0.0;
  double yaw_rate_filtered_ = 0.0;
};

// Yaw of a rotation (ZYX Euler), rad in (-pi, pi].
double YawOf(const SO3d& R_world_body);
// R = Rz(yaw) Ry(pitch) Rx(roll).
SO3d FromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad);
// (roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d RollPitchYaw(const SO3d& R_world_body);

}  // namespace mavis::sim
