#include "mavis/sensors/calibration.h"

#include <cmath>

#include "mavis/base/errors.h"

namespace mavis {

double ImuNoise::GyroSigma(double rate_hz) const { return gyro_noise_density * std::sqrt(rate_hz); }

double ImuNoise::AccelSigma(double rate_hz) const {
  return accel_noise_density * std::sqrt(rate_hz);
}

void ImuNoise::Check() const {
  MAVIS_CHECK_OPTION_GE(gyro_noise_density, 0.0);
  MAVIS_CHECK_OPTION_GE(gyro_random_walk, 0.0);
  MAVIS_CHECK_OPTION_GE(accel_noise_density, 0.0);
  MAVIS_CHECK_OPTION_GE(accel_random_walk, 0.0);
}

}  // namespace mavis
