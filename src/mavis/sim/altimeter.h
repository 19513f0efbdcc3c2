#pragma once

// Altimeter: a barometric altimeter reporting the height of its port above the take-off
// reference, with white noise and a slow drift (weather, temperature) modelled as a first-order
// Gauss-Markov process: d_k = phi d_{k-1} + sqrt(1 - phi^2) sigma_d n, phi = exp(-dt / T).
// The drift starts at 0 (the altimeter is zeroed at take-off) and wanders with standard
// deviation drift_sigma_m over times of drift_time_constant_s.

#include <cstdint>

#include "mavis/base/rng.h"
#include "mavis/geometry/se3.h"
#include "mavis/sensors/measurement.h"
#include "mavis/sim/kinematic_state.h"

namespace mavis::sim {

struct AltimeterOptions {
  double rate_hz = 50.0;
  double latency_s = 0.0;
  std::uint64_t seed = 3;
  SE3d T_body_sensor = SE3d();        // only the port position matters
  double reference_altitude_m = 0.0;  // world z that reads 0
  double noise_sigma_m = 0.1;
  double drift_sigma_m = 0.5;
  double drift_time_constant_s = 300.0;

  void Check() const;
};

class Altimeter {
 public:
  explicit Altimeter(const AltimeterOptions& options = {});

  AltitudeSample Sample(const KinematicState& body);
  double drift_m() const { return drift_m_; }
  const AltimeterOptions& options() const { return options_; }
  Timestamp latency_ns() const { return FromSeconds(options_.latency_s); }

 private:
  AltimeterOptions options_;
  Rng noise_rng_;
  Rng drift_rng_;
  double drift_m_ = 0.0;
  Timestamp last_ns_ = 0;
  bool has_last_ = false;
};

}  // namespace mavis::sim
