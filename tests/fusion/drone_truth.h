#pragma once

// Truth for the DroneEkf tests: the c1..c8 model integrated at 1 ms (RK4) with the commands
// taking effect command_delay_s after they are sent, optionally with white process noise of the
// filter's PSDs (so the filter's model is exactly right and its NEES must be chi-square), and
// the sensors of the AR.Drone seen through it: navdata (heading-frame velocity, attitude, sonar
// height), SLAM poses in a map with a known Sim3 S_world_map.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/rng.h"
#include "mavis/base/timestamp.h"
#include "mavis/fusion/drone_ekf.h"
#include "mavis/fusion/drone_model.h"
#include "mavis/geometry/sim3.h"

namespace mavis::fusion::testing {

struct TruthSample {
  Timestamp t_ns = 0;
  DroneModelState x = DroneModelState::Zero();
};

// A smooth excitation: every value in about [-0.35, 0.35].
inline DroneCommand ExcitationCommand(double t) {
  return {.roll = 0.3 * std::cos(0.4 * t),
          .pitch = 0.3 * std::sin(0.5 * t),
          .yaw_rate = 0.3 * std::sin(0.3 * t),
          .gaz = 0.25 * std::sin(0.6 * t)};
}

struct SentCommand {
  Timestamp sent_ns = 0;
  DroneCommand command;
};

class DroneTruth {
 public:
  DroneTruth(const DroneEkfOptions& options, const DroneModelState& x0, bool process_noise,
             std::uint64_t seed)
      : o_(options), x_(x0), noise_(process_noise), rng_(seed) {}

  void Send(Timestamp sent_ns, const DroneCommand& c) { commands_.push_back({sent_ns, c}); }

  // Integrates to t_ns in 1 ms steps.
  void AdvanceTo(Timestamp t_ns) {
    constexpr Timestamp kStep = 1'000'000;
    while (t_ns_ < t_ns) {
      const Timestamp next = std::min(t_ns, t_ns_ + kStep);
      const double dt = ToSeconds(next - t_ns_);
      const DroneCommand u = CommandAt(t_ns_);
      const auto f = [&](const DroneModelState& x) { return DroneModelDerivative(x, u, o_.model); };
      const DroneModelState k1 = f(x_);
      const DroneModelState k2 = f(x_ + 0.5 * dt * k1);
      const DroneModelState k3 = f(x_ + 0.5 * dt * k2);
      const DroneModelState k4 = f(x_ + dt * k3);
      x_ += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      if (noise_) {
        const double s = std::sqrt(dt);
        x_(3) += rng_.Gaussian(0.0, std::sqrt(o_.accel_xy_psd) * s);
        x_(4) += rng_.Gaussian(0.0, std::sqrt(o_.accel_xy_psd) * s);
        x_(5) += rng_.Gaussian(0.0, std::sqrt(o_.accel_z_psd) * s);
        x_(6) += rng_.Gaussian(0.0, std::sqrt(o_.attitude_rate_psd) * s);
        x_(7) += rng_.Gaussian(0.0, std::sqrt(o_.attitude_rate_psd) * s);
        x_(8) += rng_.Gaussian(0.0, std::sqrt(o_.yaw_rate_psd) * s);
        x_(9) += rng_.Gaussian(0.0, std::sqrt(o_.yaw_accel_psd) * s);
      }
      t_ns_ = next;
    }
  }

  const DroneModelState& x() const { return x_; }
  Timestamp t_ns() const { return t_ns_; }

 private:
  DroneCommand CommandAt(Timestamp t_ns) const {
    DroneCommand u;
    const Timestamp delay = FromSeconds(o_.model.command_delay_s);
    for (const SentCommand& c : commands_) {
      if (c.sent_ns + delay <= t_ns) u = c.command;
    }
    return u;
  }

  DroneEkfOptions o_;
  DroneModelState x_;
  bool noise_;
  Rng rng_;
  std::vector<SentCommand> commands_;
  Timestamp t_ns_ = 0;
};

inline NavdataSample NavdataOf(const DroneModelState& x, Timestamp t_ns, Rng& rng, double v_sigma,
                               double att_sigma, double yaw_sigma, double h_sigma,
                               double floor_m = 0.0) {
  NavdataSample n;
  n.t_ns = t_ns;
  const double c = std::cos(x(8)), s = std::sin(x(8));
  n.v_body = Eigen::Vector3d(c * x(3) + s * x(4) + rng.Gaussian(0.0, v_sigma),
                             -s * x(3) + c * x(4) + rng.Gaussian(0.0, v_sigma), 0.0);
  n.rpy_rad =
      Eigen::Vector3d(x(6) + rng.Gaussian(0.0, att_sigma), x(7) + rng.Gaussian(0.0, att_sigma),
                      WrapAngle(x(8) + rng.Gaussian(0.0, yaw_sigma)));
  n.altitude_m = x(2) - floor_m + rng.Gaussian(0.0, h_sigma);
  return n;
}

// T_map_body of the true pose through the inverse of S_world_map, with noise.
inline SE3d SlamPoseOf(const DroneModelState& x, const Sim3d& S_world_map, Rng& rng,
                       double position_sigma_m, double attitude_sigma_rad) {
  const SO3d R_world_body = RotationFromRollPitchYaw(x(6), x(7), x(8));
  const double s = S_world_map.scale();
  const SO3d R_map_world = S_world_map.rotation().inverse();
  Eigen::Vector3d p_map = R_map_world * (x.head<3>() - S_world_map.translation()) / s;
  p_map += rng.Gaussian3(position_sigma_m / s);
  const SO3d noise = SO3d::Exp(rng.Gaussian3(attitude_sigma_rad));
  return SE3d(R_map_world * R_world_body * noise, p_map);
}

}  // namespace mavis::fusion::testing
