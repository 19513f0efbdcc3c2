#pragma once

// NavdataModel: the onboard state a toy drone streams (AR.Drone "navdata", Bebop telemetry):
// horizontal velocity from its own optical flow, attitude from its own filter and altitude from
// its own sonar. Modelled as the truth, seen through what makes it imperfect:
//   velocity: v_heading (the world velocity rotated by -yaw, z dropped) taken velocity_delay_s in
//     the past (the XYZ delay of tum_ardrone, 40 ms), low-passed with velocity_time_constant_s,
//     scaled by velocity_scale, plus N(0, velocity_noise_sigma_mps^2) per axis;
//   attitude: roll, pitch, yaw plus white noise, the yaw also with a random-walk drift;
//   altitude: height above the floor straight below (a RayCaster cast along world -z; without one,
//     z - reference_altitude_m) plus white noise.
// The velocity history is kept at the sample times, so the delay resolves to whole samples when
// it is a multiple of the period (as 40 ms is of 200 Hz), and is interpolated otherwise.

#include <cstdint>
#include <deque>
#include <utility>

#include <Eigen/Core>

#include "mavis/base/rng.h"
#include "mavis/sensors/measurement.h"
#include "mavis/sim/kinematic_state.h"
#include "mavis/sim/ray_caster.h"

namespace mavis::sim {

struct NavdataModelOptions {
  double rate_hz = 200.0;  // AR.Drone 2 full navdata
  double latency_s = 0.0;
  std::uint64_t seed = 4;
  double velocity_delay_s = 0.040;
  double velocity_time_constant_s = 0.05;
  double velocity_scale = 1.0;
  double velocity_noise_sigma_mps = 0.05;
  double attitude_noise_sigma_rad = 0.002;
  double yaw_drift_rad_per_sqrt_s = 0.0005;
  double altitude_noise_sigma_m = 0.01;
  double reference_altitude_m = 0.0;
  double max_altitude_m = 10.0;  // of the downward cast

  void Check() const;
};

class NavdataModel {
 public:
  explicit NavdataModel(const NavdataModelOptions& options = {});

  // Samples must come in time order; rays may be null (altitude from z).
  NavdataSample Sample(const KinematicState& body, const RayCaster* rays = nullptr);

  const NavdataModelOptions& options() const { return options_; }
  Timestamp latency_ns() const { return FromSeconds(options_.latency_s); }

 private:
  Eigen::Vector2d DelayedVelocity(Timestamp t_ns) const;

  NavdataModelOptions options_;
  Rng velocity_rng_;
  Rng attitude_rng_;
  Rng yaw_drift_rng_;
  Rng altitude_rng_;
  std::deque<std::pair<Timestamp, Eigen::Vector2d>> history_;  // true heading-frame velocity
  Eigen::Vector2d filtered_ = Eigen::Vector2d::Zero();
  bool has_filtered_ = false;
  double yaw_drift_rad_ = 0.0;
  Timestamp last_ns_ = 0;
  bool has_last_ = false;
};

}  // namespace mavis::sim
