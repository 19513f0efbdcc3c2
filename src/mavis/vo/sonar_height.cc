#include "mavis/vo/sonar_height.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::vo {
namespace {

// Below this spacing two readings say nothing about the vertical rate.
constexpr double kMinRateDt = 1e-3;  // s

}  // namespace

void SonarHeightOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(min_range_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_range_m, min_range_m);
  MAVIS_CHECK_OPTION_GT(sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GE(hold_sigma_rate_mps, 0.0);
  MAVIS_CHECK_OPTION_GE(max_hold_s, 0.0);
  MAVIS_CHECK_OPTION_GT(max_tilt_deg, 0.0);
  MAVIS_CHECK_OPTION_LT(max_tilt_deg, 90.0);
  MAVIS_CHECK_OPTION_GT(step_threshold_m, 0.0);
  MAVIS_CHECK_OPTION_GE(step_confirm_samples, 1);
  MAVIS_CHECK_OPTION_GT(alpha, 0.0);
  MAVIS_CHECK_OPTION_LE(alpha, 1.0);
  MAVIS_CHECK_OPTION_GE(beta, 0.0);
  MAVIS_CHECK_OPTION_LT(beta, 2.0);
  MAVIS_CHECK_OPTION_GT(max_vertical_speed_mps, 0.0);
}

std::string_view ToString(SonarReading reading) {
  switch (reading) {
    case SonarReading::kAccepted:
      return "accepted";
    case SonarReading::kInitialised:
      return "initialised";
    case SonarReading::kDropout:
      return "dropout";
    case SonarReading::kTooTilted:
      return "too_tilted";
    case SonarReading::kStepPending:
      return "step_pending";
    case SonarReading::kStepAccepted:
      return "step_accepted";
  }
  return "unknown";
}

SonarHeight::SonarHeight(const SonarHeightOptions& options) : options_(options) {
  options_.Check();
}

double SonarHeight::BodyHeight(double range_m, const SO3d& R_level_body) const {
  if (!std::isfinite(range_m)) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d axis = options_.T_body_sonar.rotation() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d hit = options_.T_body_sonar.translation() + range_m * axis;
  return -(R_level_body * hit).z();
}

SonarReading SonarHeight::Add(const RangeSample& sample, const SO3d& R_level_body) {
  if (!sample.valid || !std::isfinite(sample.range_m) || sample.range_m < options_.min_range_m ||
      sample.range_m > options_.max_range_m) {
    return SonarReading::kDropout;
  }
  const Eigen::Vector3d axis_level =
      R_level_body * (options_.T_body_sonar.rotation() * Eigen::Vector3d::UnitZ());
  if (!axis_level.allFinite() ||
      -axis_level.z() < std::cos(options_.max_tilt_deg * std::numbers::pi / 180.0)) {
    return SonarReading::kTooTilted;
  }
  const double h = BodyHeight(sample.range_m, R_level_body);
  if (!initialised_) {
    initialised_ = true;
    t_last_ns_ = sample.t_ns;
    height_m_ = h;
    rate_mps_ = 0.0;
    pending_count_ = 0;
    return SonarReading::kInitialised;
  }
  if (sample.t_ns < t_last_ns_) return SonarReading::kDropout;

  const double dt = ToSeconds(sample.t_ns - t_last_ns_);
  const double predicted = height_m_ + rate_mps_ * dt;
  const double innovation = h - predicted;
  if (std::abs(innovation) <= options_.step_threshold_m) {
    height_m_ = predicted + options_.alpha * innovation;
    if (dt >= kMinRateDt) {
      rate_mps_ = std::clamp(rate_mps_ + options_.beta * innovation / dt,
                             -options_.max_vertical_speed_mps, options_.max_vertical_speed_mps);
    }
    t_last_ns_ = sample.t_ns;
    pending_count_ = 0;
    return SonarReading::kAccepted;
  }

  // A jump. Consecutive jumps that agree with each other confirm a new surface level.
  bool agrees = false;
  if (pending_count_ > 0) {
    const double pending_predicted =
        pending_height_m_ + rate_mps_ * ToSeconds(sample.t_ns - t_pending_ns_);
    agrees = std::abs(h - pending_predicted) <= options_.step_threshold_m;
  }
  pending_count_ = agrees ? pending_count_ + 1 : 1;
  pending_height_m_ = h;
  t_pending_ns_ = sample.t_ns;
  if (pending_count_ < options_.step_confirm_samples) return SonarReading::kStepPending;

  // Re-base: the surface moved by (predicted - h); the altitude carries on without a jump.
  floor_elevation_m_ += predicted - h;
  height_m_ = h;
  t_last_ns_ = sample.t_ns;
  pending_count_ = 0;
  return SonarReading::kStepAccepted;
}

HeightEstimate SonarHeight::At(Timestamp t_ns) const {
  HeightEstimate out;
  if (!initialised_) return out;
  const double dt = ToSeconds(t_ns - t_last_ns_);
  out.age_s = std::abs(dt);
  out.valid = out.age_s <= options_.max_hold_s;
  out.height_m = height_m_ + rate_mps_ * dt;
  out.altitude_m = out.height_m + floor_elevation_m_;
  out.vertical_velocity_mps = rate_mps_;
  out.sigma_m = options_.sigma_m + options_.hold_sigma_rate_mps * out.age_s;
  out.step_pending = pending_count_ > 0;
  return out;
}

void SonarHeight::Reset() {
  const SonarHeightOptions options = options_;
  *this = SonarHeight(options);
}

}  // namespace mavis::vo
