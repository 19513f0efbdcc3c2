#include "mavis/control/pid.h"

#include <algorithm>
#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::control {

void PidOptions::Check() const {
  MAVIS_CHECK_OPTION_LT(std::abs(kp), std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_LT(std::abs(ki), std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_LT(std::abs(kd), std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_GE(derivative_filter_time_s, 0.0);
  MAVIS_CHECK_OPTION_LT(derivative_filter_time_s, std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_LT(output_min, output_max);
  MAVIS_CHECK_OPTION_GT(integral_limit, 0.0);
  if (anti_windup == AntiWindup::kBackCalculation) {
    MAVIS_CHECK_OPTION_GT(tracking_time_s, 0.0);
    MAVIS_CHECK_OPTION_LT(tracking_time_s, std::numeric_limits<double>::infinity());
  }
}

Pid::Pid(const PidOptions& options) : options_(options) { options_.Check(); }

void Pid::Reset() {
  integral_ = 0.0;
  derivative_ = 0.0;
  previous_measurement_ = 0.0;
  has_previous_ = false;
  last_ = PidStep{};
}

void Pid::SetIntegral(double integral) {
  MAVIS_CHECK(std::isfinite(integral), "non-finite integral");
  integral_ = std::clamp(integral, -options_.integral_limit, options_.integral_limit);
}

PidStep Pid::Update(double setpoint, double measurement, double dt_s, double feed_forward) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    PidStep held = last_;
    held.status = PidStatus::kInvalidDt;
    return held;
  }
  if (!std::isfinite(setpoint) || !std::isfinite(measurement) || !std::isfinite(feed_forward)) {
    PidStep held = last_;
    held.status = PidStatus::kInvalidInput;
    return held;
  }
  const PidOptions& o = options_;
  const double error = setpoint - measurement;
  PidStep s;
  s.p = o.kp * error;
  s.feed_forward = feed_forward;
  if (has_previous_ && o.kd != 0.0) {
    const double tf = o.derivative_filter_time_s;
    derivative_ = (tf * derivative_ - o.kd * (measurement - previous_measurement_)) / (tf + dt_s);
  }
  s.d = derivative_;

  const auto saturate = [&](double u) { return std::clamp(u, o.output_min, o.output_max); };
  const double limit = o.integral_limit;
  double integral = std::clamp(integral_ + o.ki * dt_s * error, -limit, limit);
  double unsaturated = s.p + integral + s.d + feed_forward;
  switch (o.anti_windup) {
    case AntiWindup::kNone:
      break;
    case AntiWindup::kConditionalIntegration:
      // Integrate only when it does not push the output further into saturation.
      if ((unsaturated > o.output_max && o.ki * error > 0.0) ||
          (unsaturated < o.output_min && o.ki * error < 0.0)) {
        integral = integral_;
        unsaturated = s.p + integral + s.d + feed_forward;
      }
      break;
    case AntiWindup::kBackCalculation: {
      const double excess = saturate(unsaturated) - unsaturated;
      // A gain above 1 would overshoot the saturation limit within one step.
      const double gain = std::min(1.0, dt_s / o.tracking_time_s);
      integral = std::clamp(integral + gain * excess, -limit, limit);
      unsaturated = s.p + integral + s.d + feed_forward;
      break;
    }
  }
  integral_ = integral;
  s.i = integral;
  s.output = saturate(unsaturated);
  s.saturated = s.output != unsaturated;
  previous_measurement_ = measurement;
  has_previous_ = true;
  last_ = s;
  return s;
}

}  // namespace mavis::control
