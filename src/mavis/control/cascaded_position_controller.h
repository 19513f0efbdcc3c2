#pragma once

// CascadedPositionController: the off-board position loop of the ultralight quadrotor (thesis
// ch. 3 item 6), in the world frame (z up, gravity along -z):
//
//   position error --P, speed limit--> velocity set point (+ reference velocity feed-forward)
//   velocity error --PID per axis--> acceleration set point (+ reference acceleration feed-forward)
//   force f = m (a + g e_z) + D v (linear drag compensation), thrust limits, tilt limit
//   f, yaw --> roll, pitch (ZYX Euler, R = Rz(yaw) Ry(pitch) Rx(roll)) and collective thrust
//
// The output is the attitude + thrust interface of the vehicle: body x forward, y left, z up;
// roll > 0 banks right (accelerates along -y), pitch > 0 lowers the nose (accelerates along +x);
// thrust along body z, newtons. The tilt limit shrinks the horizontal force and keeps the
// vertical one, so height has priority. Thrust is the force projected on the current body z
// axis (the vertical acceleration stays right while the attitude catches up), or |f|.
//
// Default gains: the 50 g quadrotor of ch. 3 (mass 0.05 kg, thrust-to-weight 2, 20 deg tilt cap,
// attitude loop ~12 rad/s behind 20 ms of link latency): the velocity loop is kept ~4x slower
// than the attitude loop and the position loop ~2.5x slower than the velocity loop.

#include <string>

#include <Eigen/Core>

#include "mavis/base/constants.h"
#include "mavis/base/timestamp.h"
#include "mavis/control/pid.h"
#include "mavis/geometry/so3.h"

namespace mavis::control {

// The state estimate the controller flies on (e.g. from fusion::FlowKalmanFilter and the
// onboard attitude).
struct VehicleState {
  Timestamp t_ns = 0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  SO3d R_world_body;
};

// Where to be. Velocity and acceleration are feed-forward terms (zero for a set point).
struct PositionReference {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;  // held when !yaw_is_rate
  double yaw_rate_rad_s = 0.0;
  bool yaw_is_rate = false;
};

// The attitude + collective thrust command (the fields and conventions of
// sim::AttitudeThrustCommand; the pipeline copies them across).
struct AttitudeThrustSetpoint {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  bool yaw_is_rate = false;  // then yaw_rad is ignored and yaw_rate_rad_s held
  double thrust_n = 0.0;
};

enum class ControlStatus { kOk, kInvalidState, kInvalidTime };

struct ControlOutput {
  AttitudeThrustSetpoint command;
  Eigen::Vector3d v_setpoint_world = Eigen::Vector3d::Zero();  // after the speed limits
  Eigen::Vector3d a_setpoint_world = Eigen::Vector3d::Zero();  // before the force limits
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();       // after the force limits, N
  bool speed_limited = false;
  bool tilt_limited = false;
  bool thrust_limited = false;
  ControlStatus status = ControlStatus::kOk;
  std::string reason;  // set when status != kOk: the command is the previous one
};

struct CascadedPositionControllerOptions {
  double mass_kg = 0.050;
  double gravity_mps2 = kStandardGravity;

  double position_gain_xy = 1.2;  // 1/s: position error -> velocity set point
  double position_gain_z = 1.5;   // 1/s
  double max_speed_xy_mps = 1.0;
  double max_climb_rate_mps = 0.8;
  double max_descent_rate_mps = 0.6;
  double velocity_feed_forward = 1.0;      // weight of the reference velocity
  double acceleration_feed_forward = 1.0;  // weight of the reference acceleration

  // Velocity loops: acceleration (m/s^2) per velocity error (m/s). Their output limits are set
  // by the controller from the tilt and thrust limits.
  PidOptions velocity_xy = {.kp = 3.0, .ki = 0.3, .kd = 0.0};
  PidOptions velocity_z = {.kp = 4.0, .ki = 2.0, .kd = 0.0};

  double max_tilt_rad = 0.30;  // below the 20 deg (0.349 rad) cap of the simulated preset
  double min_thrust_n = 0.10;  // ~0.2 m g: never cut the rotors in flight
  double max_thrust_n = 0.90;  // the preset reaches 0.98 N at full rotor speed
  double max_yaw_rate_rad_s = 2.0;
  Eigen::Vector3d drag_n_per_mps = Eigen::Vector3d(0.010, 0.010, 0.015);  // compensated
  bool thrust_along_current_body_z = true;

  double first_dt_s = 0.02;  // dt of the first update (no previous time)
  double max_dt_s = 0.2;     // longer gaps are integrated as this

  void Check() const;
};

class CascadedPositionController {
 public:
  explicit CascadedPositionController(const CascadedPositionControllerOptions& options = {});

  // One control step at state.t_ns. A non-finite state or reference (kInvalidState) or a time
  // not after the previous update (kInvalidTime) leaves the loops untouched and repeats the
  // previous command (level at hover thrust before the first valid step).
  ControlOutput Update(const VehicleState& state, const PositionReference& reference);
  void Reset();

  double HoverThrust() const { return options_.mass_kg * options_.gravity_mps2; }
  const CascadedPositionControllerOptions& options() const { return options_; }

 private:
  CascadedPositionControllerOptions options_;
  Pid vx_;
  Pid vy_;
  Pid vz_;
  bool has_previous_ = false;
  Timestamp previous_t_ns_ = 0;
  AttitudeThrustSetpoint last_command_;
};

}  // namespace mavis::control
