#include "mavis/control/path_pid.h"

#include <cmath>
#include <limits>

#include "mavis/base/errors.h"

namespace mavis::control {

void PathPidOptions::Check() const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  MAVIS_CHECK_OPTION_LT(std::abs(kp), kInf);
  MAVIS_CHECK_OPTION_LT(std::abs(ki), kInf);
  MAVIS_CHECK_OPTION_LT(std::abs(kd), kInf);
  MAVIS_CHECK_OPTION_GT(n, 0.0);
  MAVIS_CHECK_OPTION_LT(n, kInf);
  MAVIS_CHECK_OPTION_GT(output_limit, 0.0);
}

namespace {

PidOptions PiOptions(const PathPidOptions& o) {
  o.Check();
  PidOptions p;
  p.kp = o.kp;
  p.ki = o.ki;
  p.kd = 0.0;
  p.derivative_filter_time_s = 0.0;
  p.output_min = -o.output_limit;
  p.output_max = o.output_limit;
  p.anti_windup = AntiWindup::kConditionalIntegration;
  return p;
}

}  // namespace

PathPid::PathPid(const PathPidOptions& options) : options_(options), pi_(PiOptions(options)) {}

void PathPid::Reset() {
  pi_.Reset();
  derivative_ = 0.0;
  previous_error_ = 0.0;
  has_previous_ = false;
}

PathPidStep PathPid::Update(double error, double error_rate, double dt_s, double feed_forward) {
  PathPidStep s;
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    s.status = PidStatus::kInvalidDt;
    s.output = pi_.last_output();
    return s;
  }
  if (!std::isfinite(error) || !std::isfinite(error_rate) || !std::isfinite(feed_forward)) {
    s.status = PidStatus::kInvalidInput;
    s.output = pi_.last_output();
    return s;
  }
  const PathPidOptions& o = options_;
  double increment = 0.0;
  if (o.derivative_on_velocity_error) {
    increment = o.kd * o.n * error_rate * dt_s;
  } else if (has_previous_) {
    increment = o.kd * o.n * (error - previous_error_);
  }
  const double derivative = (derivative_ + increment) / (1.0 + o.n * dt_s);
  // Pid integrates ki e dt: the thesis' Ki I_k with I_k = sum e T.
  const PidStep pi = pi_.Update(error, 0.0, dt_s, derivative + feed_forward);
  derivative_ = derivative;
  previous_error_ = error;
  has_previous_ = true;
  s.output = pi.output;
  s.p = pi.p;
  s.i = pi.i;
  s.d = derivative;
  s.feed_forward = feed_forward;
  s.saturated = pi.saturated;
  return s;
}

}  // namespace mavis::control
