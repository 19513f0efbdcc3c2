#pragma once

// PathPid: the discrete PID of the thesis' path follower (thesis-notes 2.2,
// `ControllerNode/PIDController.cpp`), sample time T:
//
//   I_k = I_{k-1} + e_k T
//   D_k = (D_{k-1} + Kd N (e_k - e_{k-1})) / (1 + N T)          derivative of the error, or
//   D_k = (D_{k-1} + Kd N (v_ref - v) T) / (1 + N T)            path variant: the velocity error
//   u_k = sat(Kp e_k + Ki I_k + D_k + feed_forward)
//
// (the second is the first with (e_k - e_{k-1}) / T replaced by the measured error rate, so it
// needs no differencing of a noisy position). P and I are a control::Pid (its integral,
// saturation and anti-windup); the filtered D is computed here and enters as its feed-forward,
// so anti-windup sees the whole output. Gains in SI: e in m (or rad), output in command units.

#include "mavis/control/pid.h"

namespace mavis::control {

struct PathPidOptions {
  double kp = 0.0;
  double ki = 0.0;   // per second of integrated error
  double kd = 0.0;   // per (m/s)
  double n = 100.0;  // derivative filter coefficient N, 1/s
  double output_limit = 0.4;
  bool derivative_on_velocity_error = true;  // false: the differenced error (first formula)

  void Check() const;
};

// The terms of one step are Pid's (d: the filtered derivative computed here).
using PathPidStep = PidStep;

class PathPid {
 public:
  explicit PathPid(const PathPidOptions& options = {});

  // error = reference - measured position; error_rate = v_ref - v (used by the path variant).
  PathPidStep Update(double error, double error_rate, double dt_s, double feed_forward = 0.0);
  void Reset();
  const PathPidOptions& options() const { return options_; }

 private:
  PathPidOptions options_;
  Pid pi_;
  double derivative_ = 0.0;
  double previous_error_ = 0.0;
  bool has_previous_ = false;
};

}  // namespace mavis::control
