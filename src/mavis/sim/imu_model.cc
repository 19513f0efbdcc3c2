#include "mavis/sim/imu_model.h"

#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::sim {

void ImuModelOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(rate_hz, 0.0);
  MAVIS_CHECK_OPTION_GE(latency_s, 0.0);
  MAVIS_CHECK_OPTION_GT(gravity_mps2, 0.0);
  noise.Check();
}

ImuModel::ImuModel(const ImuModelOptions& options)
    : options_(options),
      gyro_noise_rng_(Rng(options.seed).Fork(0)),
      accel_noise_rng_(Rng(options.seed).Fork(1)),
      gyro_bias_rng_(Rng(options.seed).Fork(2)),
      accel_bias_rng_(Rng(options.seed).Fork(3)),
      gyro_bias_(options.initial_gyro_bias),
      accel_bias_(options.initial_accel_bias) {
  options_.Check();
}

ImuSample ImuModel::Ideal(const KinematicState& body) const {
  const KinematicState imu = AttachedFrame(body, options_.T_body_imu);
  ImuSample sample;
  sample.t_ns = body.t_ns;
  sample.omega_body = imu.omega_body;
  sample.accel_body = SpecificForceBody(imu, options_.gravity_mps2);
  return sample;
}

ImuSample ImuModel::Sample(const KinematicState& body) {
  ImuSample sample = Ideal(body);
  if (!options_.noise_enabled) {
    sample.omega_body += gyro_bias_;
    sample.accel_body += accel_bias_;
    return sample;
  }
  const double dt = 1.0 / options_.rate_hz;
  double dt_bias = dt;
  if (has_last_) {
    MAVIS_CHECK(body.t_ns > last_ns_, "IMU sample at {} ns after {} ns", body.t_ns, last_ns_);
    dt_bias = ToSeconds(body.t_ns - last_ns_);
  }
  last_ns_ = body.t_ns;
  has_last_ = true;
  const ImuNoise& n = options_.noise;
  gyro_bias_ += gyro_bias_rng_.Gaussian3(n.gyro_random_walk * std::sqrt(dt_bias));
  accel_bias_ += accel_bias_rng_.Gaussian3(n.accel_random_walk * std::sqrt(dt_bias));
  sample.omega_body += gyro_bias_ + gyro_noise_rng_.Gaussian3(n.gyro_noise_density / std::sqrt(dt));
  sample.accel_body +=
      accel_bias_ + accel_noise_rng_.Gaussian3(n.accel_noise_density / std::sqrt(dt));
  return sample;
}

}  // namespace mavis::sim
