#pragma once

// PathFollower: the toy-drone path follower of thesis ch. 4 (thesis-notes 2.2, 2.7). Per control
// tick it takes the state estimate and the reference sample of a ReferencePath and emits the
// normalised toy-drone command (roll, pitch, yaw rate, gaz, each in [-1, 1]; the sim's
// ToyDroneCommand signs: roll > 0 accelerates along body -y, pitch > 0 along +x, yaw_rate > 0
// turns left, gaz > 0 climbs):
//
//   e_body  = Rz(-yaw) (p_ref - p),   de_body = Rz(-yaw) (v_ref - v)   (heading frame)
//   pitch   = PathPid(e_body.x, de_body.x) + k_ff (v_ref + a_ref / c1)_body.x
//   roll    = PathPid(e_body.y, de_body.y) - k_ff (v_ref + a_ref / c1)_body.y
//   gaz     = PathPid(e_z, de_z)           + v_ref_z / c8, divided by descent_gain when < 0
//   yaw_rate = sat(k_yaw wrap(yaw_ref - yaw))                     (yaw and height hold)
//
// with the D terms on the velocity error (the thesis' path variant) and a model-based velocity
// feed-forward k_ff = 1 / (c2 c4) on v_ref + a_ref / c1, the command that makes the identified
// model fly the reference. The caller gives the reference sample one command latency ahead (the
// time the command takes effect).

#include <string>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/control/cascaded_position_controller.h"
#include "mavis/control/path_pid.h"
#include "mavis/control/reference_path.h"

namespace mavis::control {

// The command of the toy-drone interface (copied into sim::ToyDroneCommand by the pipeline,
// gaz -> vertical_speed).
struct ToyDroneSetpoint {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw_rate = 0.0;
  double gaz = 0.0;
};

struct PathFollowerOptions {
  PathPidOptions roll;   // body-y error (m) -> roll command
  PathPidOptions pitch;  // body-x error (m) -> pitch command
  PathPidOptions gaz;    // z error (m) -> gaz command
  double yaw_kp = 1.0;   // yaw-rate command per rad of yaw error
  double yaw_limit = 0.4;
  double velocity_feed_forward_xy = 0.0;  // tilt command per m/s of reference velocity
  double velocity_feed_forward_z = 0.0;   // gaz per m/s
  // The identified model descends descent_gain times faster per unit of gaz than it climbs
  // (tum_ardrone: g(u) = 2u for u < 0). A negative gaz is divided by it, so that the height loop
  // and its feed-forward see one plant gain both ways; 1: symmetric.
  double descent_gain = 1.0;
  // The reference acceleration enters the velocity feed-forward as v_ref + this x a_ref: the
  // model's v' = c1 (c2 c4 u - v) is held on the reference by u = (v_ref + a_ref / c1) / (c2 c4).
  double acceleration_feed_forward_s = 0.0;
  double first_dt_s = 0.04;  // dt of the first update
  double max_dt_s = 0.2;     // longer gaps are taken as this

  void Check() const;
};

// Table 4.1 of the thesis (the gains of `PositionController.cpp`) converted to SI: position in
// m instead of mm (Kp, Ki, Kd x 1000), output the normalised command saturated at +-0.4, N as
// given. The signs are those that stabilise each loop in the mavis frames: the table's pitch
// gains are negative because the AR.Drone's native pitch command is nose-up positive, which our
// interface negates; our roll > 0 accelerates along -y, so the roll gains on the body-y error
// are negative. Velocity feed-forward 1 / (c2 c4) and 1 / c8 of the identified model.
PathFollowerOptions ArDrone2PathFollowerOptions();

struct PathFollowerOutput {
  ToyDroneSetpoint command;
  Eigen::Vector3d error_body = Eigen::Vector3d::Zero();  // heading-frame position error, m
  double yaw_error_rad = 0.0;
  ControlStatus status = ControlStatus::kOk;
  std::string reason;  // when not kOk: the previous command is repeated
};

class PathFollower {
 public:
  explicit PathFollower(const PathFollowerOptions& options = ArDrone2PathFollowerOptions());

  // One tick at state.t_ns. A non-finite state/reference (kInvalidState) or a time not after
  // the previous tick (kInvalidTime) repeats the previous command and leaves the loops untouched.
  PathFollowerOutput Update(const VehicleState& state, const PathSample& reference);
  void Reset();
  const PathFollowerOptions& options() const { return options_; }

 private:
  PathFollowerOptions options_;
  PathPid roll_;
  PathPid pitch_;
  PathPid gaz_;
  bool has_previous_ = false;
  Timestamp previous_t_ns_ = 0;
  ToyDroneSetpoint last_;
};

}  // namespace mavis::control
