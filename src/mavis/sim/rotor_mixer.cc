#include "mavis/sim/rotor_mixer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace mavis::sim {

RotorMixer::RotorMixer(const QuadrotorParams& params)
    : k_f_(params.thrust_coefficient), k_m_(params.torque_coefficient) {
  const double d = params.arm_length_m / std::sqrt(2.0);
  positions_ = {Eigen::Vector3d(d, -d, 0.0), Eigen::Vector3d(d, d, 0.0),
                Eigen::Vector3d(-d, d, 0.0), Eigen::Vector3d(-d, -d, 0.0)};
  min_thrust_ = k_f_ * params.min_rotor_speed_rad_s * params.min_rotor_speed_rad_s;
  max_thrust_ = k_f_ * params.max_rotor_speed_rad_s * params.max_rotor_speed_rad_s;
  const double kappa = k_m_ / k_f_;
  for (int i = 0; i < 4; ++i) {
    // r x (0, 0, T) = (y T, -x T, 0).
    allocation_.col(i) << 1.0, positions_[i].y(), -positions_[i].x(), -spins_[i] * kappa;
  }
  allocation_inverse_ = allocation_.inverse();
}

Wrench RotorMixer::WrenchFromSpeeds(const Eigen::Vector4d& rotor_speed_rad_s) const {
  const Eigen::Vector4d thrusts = k_f_ * rotor_speed_rad_s.cwiseAbs2();
  const Eigen::Vector4d w = allocation_ * thrusts;
  return {w[0], w.tail<3>()};
}

Eigen::Vector4d RotorMixer::ThrustsFromWrench(double thrust, const Eigen::Vector3d& torque) const {
  Eigen::Vector4d w;
  w << thrust, torque;
  return allocation_inverse_ * w;
}

Eigen::Vector4d RotorMixer::SpeedsFromWrench(const Wrench& wrench) const {
  const double lo = min_thrust_;
  const double hi = max_thrust_;
  auto fits = [&](const Eigen::Vector4d& t) { return t.minCoeff() >= lo && t.maxCoeff() <= hi; };

  Eigen::Vector4d thrusts = ThrustsFromWrench(wrench.thrust_n, wrench.torque_body);
  if (!fits(thrusts)) {
    // Roll/pitch part around the collective, then as much yaw as still fits.
    const Eigen::Vector3d roll_pitch(wrench.torque_body.x(), wrench.torque_body.y(), 0.0);
    Eigen::Vector4d differential = ThrustsFromWrench(0.0, roll_pitch);
    const double spread = differential.maxCoeff() - differential.minCoeff();
    if (spread > hi - lo) differential *= (hi - lo) / spread;
    // Collective per rotor closest to the request that keeps every rotor within bounds.
    const double collective = std::clamp(0.25 * wrench.thrust_n, lo - differential.minCoeff(),
                                         hi - differential.maxCoeff());
    const Eigen::Vector4d base = Eigen::Vector4d::Constant(collective) + differential;
    const Eigen::Vector4d yaw =
        ThrustsFromWrench(0.0, Eigen::Vector3d(0.0, 0.0, wrench.torque_body.z()));
    double scale = 1.0;  // of the yaw part
    for (int i = 0; i < 4; ++i) {
      if (yaw[i] > 0.0) scale = std::min(scale, std::max(0.0, hi - base[i]) / yaw[i]);
      if (yaw[i] < 0.0) scale = std::min(scale, std::max(0.0, base[i] - lo) / -yaw[i]);
    }
    thrusts = base + scale * yaw;
  }
  Eigen::Vector4d speeds;
  for (int i = 0; i < 4; ++i) speeds[i] = std::sqrt(std::clamp(thrusts[i], lo, hi) / k_f_);
  return speeds;
}

}  // namespace mavis::sim
