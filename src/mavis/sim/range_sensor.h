#pragma once

// RangeSensor: an ultrasonic range finder (sonar) measuring along its +z axis, mounted at
// T_body_sensor (by default under the body, looking straight down). The true range is the first
// hit of the scene's RayCaster along that axis, so a tilted vehicle reads the slant range
// h / (cos(roll) cos(pitch)) over a flat floor and a step in the floor shows as a step in range.
// Reading = true range + N(0, sigma^2) with sigma = noise_sigma_m + noise_sigma_per_m * range.
// valid = false (range_m = 0) when the echo is lost: no hit within max_range_m, a reading below
// min_range_m or above max_range_m, or a random dropout. Every sample draws the same random
// numbers whatever the geometry, so a scene change never shifts the noise of later samples.

#include <cstdint>
#include <numbers>

#include "mavis/base/rng.h"
#include "mavis/geometry/se3.h"
#include "mavis/sensors/measurement.h"
#include "mavis/sim/kinematic_state.h"
#include "mavis/sim/ray_caster.h"

namespace mavis::sim {

struct RangeSensorOptions {
  double rate_hz = 25.0;
  double latency_s = 0.0;
  std::uint64_t seed = 2;
  SE3d T_body_sensor = SE3d(SO3d::RotX(std::numbers::pi), Eigen::Vector3d::Zero());
  double min_range_m = 0.2;
  double max_range_m = 6.0;
  double noise_sigma_m = 0.01;
  double noise_sigma_per_m = 0.0;  // range-proportional part
  double dropout_probability = 0.0;

  void Check() const;
};

class RangeSensor {
 public:
  explicit RangeSensor(const RangeSensorOptions& options = {});

  RangeSample Sample(const KinematicState& body, const RayCaster& rays);
  // The noise-free range along the axis, or a negative value when nothing is hit.
  double TrueRange(const KinematicState& body, const RayCaster& rays) const;

  const RangeSensorOptions& options() const { return options_; }
  Timestamp latency_ns() const { return FromSeconds(options_.latency_s); }

 private:
  RangeSensorOptions options_;
  Rng rng_;
};

}  // namespace mavis::sim
