#include "mavis/fusion/attitude_filter.h"

#include <algorithm>
#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::fusion {

void AttitudeFilterOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(kp_rad_s, 0.0);
  MAVIS_CHECK_OPTION_GE(ki_rad_s2, 0.0);
  MAVIS_CHECK_OPTION_GT(gravity_mps2, 0.0);
  MAVIS_CHECK_OPTION_GT(max_specific_force_deviation, 0.0);
  MAVIS_CHECK_OPTION_GE(max_gyro_bias_rad_s, 0.0);
  MAVIS_CHECK_OPTION_GT(max_dt_s, 0.0);
}

AttitudeFilter::AttitudeFilter(const AttitudeFilterOptions& options) : options_(options) {
  options_.Check();
}

void AttitudeFilter::Initialise(Timestamp t_ns, const SO3d& R_world_body,
                                const Eigen::Vector3d& gyro_bias) {
  estimate_ = AttitudeEstimate{.t_ns = t_ns, .R_world_body = R_world_body, .gyro_bias = gyro_bias};
  initialised_ = true;
}

void AttitudeFilter::InitialiseFromAccelerometer(const ImuSample& imu, double yaw_rad) {
  const Eigen::Vector3d f = imu.accel_body;
  // Level attitude whose body z is along the measured specific force (gravity reaction).
  const double roll = std::atan2(f.y(), f.z());
  const double pitch = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
  Initialise(imu.t_ns, SO3d::RotZ(yaw_rad) * SO3d::RotY(pitch) * SO3d::RotX(roll));
}

FilterStatus AttitudeFilter::Update(const ImuSample& imu,
                                    const std::optional<Eigen::Vector3d>& a_world) {
  if (!imu.omega_body.allFinite() || !imu.accel_body.allFinite() ||
      (a_world && !a_world->allFinite())) {
    return FilterStatus::kInvalidInput;
  }
  if (!initialised_) {
    InitialiseFromAccelerometer(imu);
    return FilterStatus::kAccepted;
  }
  if (imu.t_ns < estimate_.t_ns) return FilterStatus::kOutOfOrder;
  if (imu.t_ns == estimate_.t_ns) return FilterStatus::kDuplicateTime;
  const double dt = std::min(ToSeconds(imu.t_ns - estimate_.t_ns), options_.max_dt_s);

  // Predict with the gyro first, so that the tilt error compares the specific force at t with
  // the attitude at t (not at the previous sample, which would lag by omega dt).
  Eigen::Vector3d& bias = estimate_.gyro_bias;
  estimate_.omega_body = imu.omega_body - bias;
  const SO3d R = estimate_.R_world_body * SO3d::Exp(estimate_.omega_body * dt);
  Eigen::Vector3d f = imu.accel_body;
  if (a_world) f -= R.inverse() * *a_world;  // keep only the gravity reaction
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();
  const double g = options_.gravity_mps2;
  if (std::abs(f.norm() - g) < options_.max_specific_force_deviation * g) {
    const Eigen::Vector3d up_body_predicted = R.inverse() * Eigen::Vector3d::UnitZ();
    correction = f.normalized().cross(up_body_predicted);
  }
  bias -= options_.ki_rad_s2 * correction * dt;
  bias = bias.cwiseMax(-options_.max_gyro_bias_rad_s).cwiseMin(options_.max_gyro_bias_rad_s);
  estimate_.R_world_body = R * SO3d::Exp(options_.kp_rad_s * correction * dt);
  estimate_.t_ns = imu.t_ns;
  return FilterStatus::kAccepted;
}

}  // namespace mavis::fusion
