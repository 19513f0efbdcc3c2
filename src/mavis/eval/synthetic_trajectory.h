#pragma once

// Synthetic trajectories with known errors, for checking the metrics and for `mavis demo`:
// a kinematic MAV flight (no dynamics, no world) and a perturbed copy of it that plays the role
// of an estimate with a known frame offset, drift and noise.

#include <cstdint>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/sim3.h"
#include "mavis/geometry/trajectory.h"

namespace mavis::eval {

// A figure-eight in the horizontal plane (x = a sin(w t), y = b sin(2 w t)) over a slow vertical
// oscillation, flown at constant period. The body x axis is yawed along the horizontal velocity
// and the body z axis tilts along the thrust direction a + g e_z, as a quadrotor's does.
// Poses are T_world_body, world z-up.
struct SyntheticFlightOptions {
  double duration_s = 60.0;
  double rate_hz = 200.0;
  double half_width_m = 4.0;  // a
  double half_depth_m = 2.0;  // b
  double period_s = 20.0;     // one figure-eight
  double height_m = 1.5;      // mean altitude
  double climb_m = 0.5;       // amplitude of the vertical oscillation
  double climb_period_s = 30.0;
  Timestamp start_ns = 1'700'000'000'000'000'000;  // a realistic epoch, in ns

  void Check() const;
};

Trajectory MakeFigureEightFlight(const SyntheticFlightOptions& options);

// How an "estimate" is made from a reference. Errors are drawn in the reference frame and
// metres, then the estimate is mapped into its own frame:
//   T_est_k = S_est_ref.TransformPose((R_k Exp(n_r), p_k + w_k + n_p))
// with n_p ~ N(0, position_noise_sigma_m^2 I) white, n_r ~ N(0, rotation_noise_sigma_rad^2 I)
// and w_k a random walk with increments N(0, drift_sigma_m_per_sqrt_s^2 dt I), w_0 = 0.
// After a Sim3 alignment without drift, the ATE rmse is ~ sqrt(3) position_noise_sigma_m.
struct TrajectoryPerturbation {
  Sim3d S_est_ref{};  // the estimate's frame and scale relative to the reference
  double position_noise_sigma_m = 0.0;
  double rotation_noise_sigma_rad = 0.0;
  double drift_sigma_m_per_sqrt_s = 0.0;
  std::uint64_t seed = 1;

  void Check() const;
};

Trajectory PerturbTrajectory(const Trajectory& reference, const TrajectoryPerturbation& options);

}  // namespace mavis::eval
