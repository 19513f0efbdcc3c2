#pragma once

// Pid: a discrete PID controller, u = Kp e + I + D + feed-forward, e = set point - measurement.
//  - P on the error.
//  - D on the measurement (no kick when the set point jumps), filtered by a first-order low-pass:
//    D(s) = -Kd s / (1 + Tf s) Y(s), discretised by backward Euler:
//      D_k = (Tf D_{k-1} - Kd (y_k - y_{k-1})) / (Tf + dt)
//    (the thesis code's (D_{k-1} + Kd N (e_k - e_{k-1})) / (1 + N T) with N = 1/Tf). The first
//    step after a reset has no previous measurement and gives D = 0. Tf = 0: a plain difference.
//  - I by backward Euler, I_k = I_{k-1} + Ki dt e_k, with anti-windup: conditional integration
//    (the integral does not move further while the output is saturated in the direction of the
//    error) or back-calculation (I_k += dt/Tt (u_sat - u_unsat)); and an optional clamp.
//  - The output is saturated to [output_min, output_max].
// dt in seconds; a non-positive or non-finite dt, or a non-finite input, leaves the state
// untouched and repeats the last output with a status (never NaN).

#include <limits>

namespace mavis::control {

enum class AntiWindup { kNone, kConditionalIntegration, kBackCalculation };

struct PidOptions {
  double kp = 1.0;
  double ki = 0.0;                         // 1/s relative to kp: I = ki * integral of e
  double kd = 0.0;                         // s
  double derivative_filter_time_s = 0.02;  // Tf of the derivative low-pass; 0 = none
  double output_min = -std::numeric_limits<double>::infinity();
  double output_max = std::numeric_limits<double>::infinity();
  double integral_limit = std::numeric_limits<double>::infinity();  // |I| clamp
  AntiWindup anti_windup = AntiWindup::kConditionalIntegration;
  double tracking_time_s = 0.1;  // Tt of back-calculation

  void Check() const;  // throws InvalidOptions naming the field
};

enum class PidStatus { kOk, kInvalidDt, kInvalidInput };

// The terms of one step, for logging and tests.
struct PidStep {
  double output = 0.0;  // saturated
  double p = 0.0;
  double i = 0.0;
  double d = 0.0;
  double feed_forward = 0.0;
  bool saturated = false;
  PidStatus status = PidStatus::kOk;
};

class Pid {
 public:
  explicit Pid(const PidOptions& options = {});

  PidStep Update(double setpoint, double measurement, double dt_s, double feed_forward = 0.0);
  // Clears the integral, the derivative filter and the previous measurement.
  void Reset();
  // Sets the integral (e.g. to start at the hover thrust without a transient).
  void SetIntegral(double integral);

  double integral() const { return integral_; }
  double last_output() const { return last_.output; }
  const PidStep& last_step() const { return last_; }
  const PidOptions& options() const { return options_; }

 private:
  PidOptions options_;
  double integral_ = 0.0;
  double derivative_ = 0.0;
  double previous_measurement_ = 0.0;
  bool has_previous_ = false;
  PidStep last_;
};

}  // namespace mavis::control
