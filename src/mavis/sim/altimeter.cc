#include "mavis/sim/altimeter.h"

#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::sim {

void AltimeterOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(rate_hz, 0.0);
  MAVIS_CHECK_OPTION_GE(latency_s, 0.0);
  MAVIS_CHECK_OPTION_GE(noise_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GE(drift_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GT(drift_time_constant_s, 0.0);
}

Altimeter::Altimeter(const AltimeterOptions& options)
    : options_(options),
      noise_rng_(Rng(options.seed).Fork(0)),
      drift_rng_(Rng(options.seed).Fork(1)) {
  options_.Check();
}

AltitudeSample Altimeter::Sample(const KinematicState& body) {
  if (has_last_) {
    MAVIS_CHECK(body.t_ns > last_ns_, "altimeter sample at {} ns after {} ns", body.t_ns, last_ns_);
    const double dt = ToSeconds(body.t_ns - last_ns_);
    const double phi = std::exp(-dt / options_.drift_time_constant_s);
    drift_m_ = phi * drift_m_ +
               std::sqrt(1.0 - phi * phi) * drift_rng_.Gaussian(0.0, options_.drift_sigma_m);
  }
  last_ns_ = body.t_ns;
  has_last_ = true;
  const Eigen::Vector3d port = body.T_world_body * options_.T_body_sensor.translation();
  AltitudeSample sample;
  sample.t_ns = body.t_ns;
  sample.altitude_m = port.z() - options_.reference_altitude_m + drift_m_ +
                      noise_rng_.Gaussian(0.0, options_.noise_sigma_m);
  return sample;
}

}  // namespace mavis::sim
