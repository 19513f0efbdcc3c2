#include "mavis/sim/navdata_model.h"

#include <cmath>
#include <numbers>

#include "mavis/base/errors.h"
#include "mavis/sim/flight_controller.h"

namespace mavis::sim {

void NavdataModelOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(rate_hz, 0.0);
  MAVIS_CHECK_OPTION_GE(latency_s, 0.0);
  MAVIS_CHECK_OPTION_GE(velocity_delay_s, 0.0);
  MAVIS_CHECK_OPTION_GE(velocity_time_constant_s, 0.0);
  MAVIS_CHECK_OPTION_GT(velocity_scale, 0.0);
  MAVIS_CHECK_OPTION_GE(velocity_noise_sigma_mps, 0.0);
  MAVIS_CHECK_OPTION_GE(attitude_noise_sigma_rad, 0.0);
  MAVIS_CHECK_OPTION_GE(yaw_drift_rad_per_sqrt_s, 0.0);
  MAVIS_CHECK_OPTION_GE(altitude_noise_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_altitude_m, 0.0);
}

NavdataModel::NavdataModel(const NavdataModelOptions& options)
    : options_(options),
      velocity_rng_(Rng(options.seed).Fork(0)),
      attitude_rng_(Rng(options.seed).Fork(1)),
      yaw_drift_rng_(Rng(options.seed).Fork(2)),
      altitude_rng_(Rng(options.seed).Fork(3)) {
  options_.Check();
}

Eigen::Vector2d NavdataModel::DelayedVelocity(Timestamp t_ns) const {
  const Timestamp target = t_ns - FromSeconds(options_.velocity_delay_s);
  if (target <= history_.front().first) return history_.front().second;
  for (std::size_t i = 1; i < history_.size(); ++i) {
    if (history_[i].first >= target) {
      const auto& [t0, v0] = history_[i - 1];
      const auto& [t1, v1] = history_[i];
      const double f = static_cast<double>(target - t0) / static_cast<double>(t1 - t0);
      return v0 + f * (v1 - v0);
    }
  }
  return history_.back().second;
}

NavdataSample NavdataModel::Sample(const KinematicState& body, const RayCaster* rays) {
  const double dt = has_last_ ? ToSeconds(body.t_ns - last_ns_) : 1.0 / options_.rate_hz;
  MAVIS_CHECK(!has_last_ || body.t_ns > last_ns_, "navdata sample at {} ns after {} ns", body.t_ns,
              last_ns_);
  last_ns_ = body.t_ns;
  has_last_ = true;

  const SO3d& R = body.T_world_body.rotation();
  const Eigen::Vector3d rpy = RollPitchYaw(R);
  const Eigen::Vector3d v_heading = SO3d::RotZ(-rpy.z()) * body.v_world;
  history_.emplace_back(body.t_ns, v_heading.head<2>());
  // Keep one sample older than the delay for the interpolation.
  const Timestamp keep_after = body.t_ns - FromSeconds(options_.velocity_delay_s);
  while (history_.size() > 2 && history_[1].first <= keep_after) history_.pop_front();
  const Eigen::Vector2d delayed = DelayedVelocity(body.t_ns);
  if (!has_filtered_) {
    filtered_ = delayed;
    has_filtered_ = true;
  } else if (options_.velocity_time_constant_s > 0.0) {
    filtered_ = delayed + (filtered_ - delayed) * std::exp(-dt / options_.velocity_time_constant_s);
  } else {
    filtered_ = delayed;
  }

  yaw_drift_rad_ += yaw_drift_rng_.Gaussian(0.0, options_.yaw_drift_rad_per_sqrt_s * std::sqrt(dt));
  NavdataSample sample;
  sample.t_ns = body.t_ns;
  const Eigen::Vector2d v = options_.velocity_scale * filtered_;
  sample.v_body =
      Eigen::Vector3d(v.x() + velocity_rng_.Gaussian(0.0, options_.velocity_noise_sigma_mps),
                      v.y() + velocity_rng_.Gaussian(0.0, options_.velocity_noise_sigma_mps), 0.0);
  sample.rpy_rad = rpy + attitude_rng_.Gaussian3(options_.attitude_noise_sigma_rad);
  sample.rpy_rad.z() = std::remainder(sample.rpy_rad.z() + yaw_drift_rad_, 2.0 * std::numbers::pi);

  double height = body.T_world_body.translation().z() - options_.reference_altitude_m;
  if (rays != nullptr) {
    const auto hit = rays->Cast(body.T_world_body.translation(), -Eigen::Vector3d::UnitZ(),
                                options_.max_altitude_m);
    height = hit ? hit->distance_m : options_.max_altitude_m;
  }
  sample.altitude_m = height + altitude_rng_.Gaussian(0.0, options_.altitude_noise_sigma_m);
  return sample;
}

}  // namespace mavis::sim
