#include "mavis/sim/range_sensor.h"

#include <algorithm>

#include "mavis/base/errors.h"

namespace mavis::sim {

void RangeSensorOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(rate_hz, 0.0);
  MAVIS_CHECK_OPTION_GE(latency_s, 0.0);
  MAVIS_CHECK_OPTION_GE(min_range_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_range_m, min_range_m);
  MAVIS_CHECK_OPTION_GE(noise_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GE(noise_sigma_per_m, 0.0);
  MAVIS_CHECK_OPTION_GE(dropout_probability, 0.0);
  MAVIS_CHECK_OPTION_LE(dropout_probability, 1.0);
}

RangeSensor::RangeSensor(const RangeSensorOptions& options)
    : options_(options), rng_(options.seed) {
  options_.Check();
}

double RangeSensor::TrueRange(const KinematicState& body, const RayCaster& rays) const {
  const SE3d T_world_sensor = body.T_world_body * options_.T_body_sensor;
  const Eigen::Vector3d axis = T_world_sensor.rotation() * Eigen::Vector3d::UnitZ();
  // Look a little beyond max range so that a reading just above it is reported as such.
  const auto hit = rays.Cast(T_world_sensor.translation(), axis, 1.5 * options_.max_range_m);
  return hit ? hit->distance_m : -1.0;
}

RangeSample RangeSensor::Sample(const KinematicState& body, const RayCaster& rays) {
  const double n = rng_.Gaussian();
  const double u = rng_.Uniform();
  RangeSample sample;
  sample.t_ns = body.t_ns;
  const double truth = TrueRange(body, rays);
  const double range =
      truth + n * (options_.noise_sigma_m + options_.noise_sigma_per_m * std::max(truth, 0.0));
  sample.valid = truth >= 0.0 && u >= options_.dropout_probability &&
                 range >= options_.min_range_m && range <= options_.max_range_m;
  sample.range_m = sample.valid ? range : 0.0;
  return sample;
}

}  // namespace mavis::sim
