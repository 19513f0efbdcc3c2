#pragma once

// Quadrotor: 6-DoF rigid-body simulation of an X quadrotor with first-order rotor dynamics,
// linear body drag, ground contact and the onboard FlightController, stepped with RK4 at a fixed
// step (1 kHz by default) in int64 nanoseconds.
//
// Dynamics (world z up, body x forward, y left, z up):
//   p' = v
//   m v' = R (0, 0, sum_i k_f w_i^2) - R D R^T v - m g e_z
//   R' = R [omega]x
//   J omega' = tau(w) - omega x J omega
//   w_i' = (w_cmd_i - w_i) / tau_motor
// The controller runs once per step on the state at the start of the step, after applying
// every command released by then (commands wait QuadrotorParams::command_latency_s).
//
// Ground contact: the floor height comes from a callback (or a constant). Touching it stops the
// vertical motion (no penetration, no bounce), levels the body (the feet are flat) and stops
// rotation; while the rotors lift less than the weight the vehicle rests, and slides with
// Coulomb friction if it had horizontal speed. At rest the IMU's specific force is +g along
// body z, as on a real vehicle before take-off.

#include <functional>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"
#include "mavis/sim/delay_line.h"
#include "mavis/sim/flight_controller.h"
#include "mavis/sim/kinematic_state.h"
#include "mavis/sim/quadrotor_commands.h"
#include "mavis/sim/quadrotor_params.h"
#include "mavis/sim/rotor_mixer.h"

namespace mavis::sim {

struct QuadrotorOptions {
  Timestamp step_ns = 1'000'000;  // physics and onboard control step
  Timestamp start_ns = 0;
  SE3d T_world_body_initial = SE3d(SO3d(), Eigen::Vector3d(0.0, 0.0, 0.0));
  Eigen::Vector3d v_world_initial = Eigen::Vector3d::Zero();
  // On the ground: z is snapped to the floor, roll and pitch are zeroed, rotors stopped and the
  // command is MotorsOff. In the air: rotors at hover speed (unless rotors_start_stopped) and
  // the command is a zero VelocityCommand (hold).
  bool start_on_ground = true;
  bool rotors_start_stopped = false;
  double floor_height_m = 0.0;  // used unless SetFloor() gives a height field
  double gravity_mps2 = kStandardGravity;

  void Check() const;
};

class Quadrotor {
 public:
  explicit Quadrotor(const QuadrotorParams& params, const QuadrotorOptions& options = {});

  // Floor height (world z, metres) under a horizontal position; replaces floor_height_m.
  void SetFloor(std::function<double(double x_m, double y_m)> floor_height_m);

  // A command sent at sent_ns (>= time_ns() and >= the previous one) reaches the autopilot at
  // sent_ns + command_latency_s, at the first physics step starting at or after that time.
  void SendCommand(Timestamp sent_ns, QuadrotorCommand command);

  // Integrates up to t_ns (>= time_ns()). Whole steps are taken on the fixed grid
  // start_ns + k step_ns; a time between grid points is reached by a partial step from the last
  // grid point that is not kept, so querying at sensor times never changes the flight.
  void AdvanceTo(Timestamp t_ns);

  Timestamp time_ns() const { return now_ns_; }
  const QuadrotorState& state() const { return current_.state; }
  bool on_ground() const { return current_.on_ground; }
  // Pose, velocity, acceleration and rates at time_ns(), for the sensor models.
  KinematicState kinematics() const;
  SE3d T_world_body() const { return SE3d(state().R_world_body, state().p_world); }
  const QuadrotorParams& params() const { return params_; }
  const RotorMixer& mixer() const { return mixer_; }
  const FlightController& controller() const { return controller_; }
  double gravity() const { return options_.gravity_mps2; }
  // Rotor speed set points of the current step.
  const Eigen::Vector4d& rotor_commands() const { return rotor_commands_; }

 private:
  struct Phase {
    QuadrotorState state;
    bool on_ground = false;
  };
  struct Derivative {
    Eigen::Vector3d dp, dv, domega;
    Eigen::Vector3d omega;  // for the attitude update
    Eigen::Vector4d dw;
  };

  Derivative Evaluate(const QuadrotorState& s) const;
  Phase Step(const Phase& phase, double h) const;
  Phase StepGround(const Phase& phase, double h) const;
  double FloorAt(const Eigen::Vector3d& p) const;
  // Runs the autopilot for the step starting at grid_ns_, once.
  void EnsureControl();
  void StepGrid();

  QuadrotorParams params_;
  QuadrotorOptions options_;
  RotorMixer mixer_;
  FlightController controller_;
  std::function<double(double, double)> floor_;
  DelayLine<QuadrotorCommand> commands_;
  QuadrotorCommand active_command_;
  Eigen::Vector4d rotor_commands_ = Eigen::Vector4d::Zero();
  Phase grid_;     // state at grid_ns_
  Phase current_;  // state at now_ns_ (grid_ or a partial step from it)
  Timestamp grid_ns_ = 0;
  Timestamp now_ns_ = 0;
  bool control_ready_ = false;  // rotor_commands_ hold the output for the step at grid_ns_
};

}  // namespace mavis::sim
