#pragma once

// SonarHeight: the height of the body above the surface under it, from a downward sonar, with
// the three things real sonars need (anchors.md section 1): tilt correction, dropout hold and
// floor-step gating.
//
// - Tilt: the sonar measures the slant range r along its +z axis, mounted at T_body_sonar. Over
//   a horizontal surface the body height is h = -[R_level_body (p_sonar + r a_sonar)]_z, i.e.
//   r cos(roll) cos(pitch) for a sonar at the body origin looking straight down. Roll and pitch
//   come from the caller (R_level_body, see gyro_integrator.h); readings beyond max_tilt_deg
//   are refused (the cone then echoes off-axis).
// - Tracking: an alpha–beta filter on (h, dh/dt).
// - Dropouts (valid = false, non-finite, outside [min_range_m, max_range_m]): the estimate is
//   extrapolated with dh/dt and held for at most max_hold_s, then it is unknown.
// - Floor steps: a reading farther than step_threshold_m from the prediction (a jump the
//   vertical velocity does not explain) is held back. A lone one is a spike and is dropped; if
//   step_confirm_samples consecutive readings agree with each other at the new level, the
//   surface under the vehicle has changed (table, stairs, box): the height re-bases to the
//   new surface and floor_elevation_m takes the step, so altitude_m = height + floor
//   elevation stays continuous while height_m (what scales the optical flow) jumps.
// Times in the IMU clock; metres, seconds.

#include <cstdint>
#include <numbers>
#include <string_view>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"
#include "mavis/sensors/measurement.h"

namespace mavis::vo {

struct SonarHeightOptions {
  SE3d T_body_sonar = SE3d(SO3d::RotX(std::numbers::pi), Eigen::Vector3d::Zero());
  double min_range_m = 0.05;
  double max_range_m = 8.0;
  double sigma_m = 0.01;             // 1-sigma of one reading
  double hold_sigma_rate_mps = 0.2;  // sigma growth while extrapolating over a dropout
  double max_hold_s = 0.5;
  double max_tilt_deg = 40.0;
  double step_threshold_m = 0.10;
  int step_confirm_samples = 2;
  double alpha = 0.5;  // alpha–beta gains of the height filter
  double beta = 0.1;
  double max_vertical_speed_mps = 3.0;  // bound on the filter's dh/dt

  void Check() const;
};

enum class SonarReading : std::uint8_t {
  kAccepted,
  kInitialised,  // the first usable reading
  kDropout,      // invalid, non-finite or out of range
  kTooTilted,
  kStepPending,   // jump held back: spike or a step not yet confirmed
  kStepAccepted,  // confirmed floor step: re-based
};
std::string_view ToString(SonarReading reading);

struct HeightEstimate {
  bool valid = false;
  double height_m = 0.0;    // body above the surface under it
  double altitude_m = 0.0;  // body above the first surface seen (continuous)
  double vertical_velocity_mps = 0.0;
  double sigma_m = 0.0;
  double age_s = 0.0;  // since the last accepted reading
  bool step_pending = false;
};

class SonarHeight {
 public:
  explicit SonarHeight(const SonarHeightOptions& options = {});

  // Readings in time order; one earlier than the last accepted one is refused as a dropout.
  SonarReading Add(const RangeSample& sample, const SO3d& R_level_body);

  // The estimate at time t (extrapolated from the last accepted reading).
  HeightEstimate At(Timestamp t_ns) const;

  bool initialised() const { return initialised_; }
  double floor_elevation_m() const { return floor_elevation_m_; }
  // The tilt-corrected body height of a reading, before any gating (NaN if unusable).
  double BodyHeight(double range_m, const SO3d& R_level_body) const;

  void Reset();
  const SonarHeightOptions& options() const { return options_; }

 private:
  SonarHeightOptions options_;
  bool initialised_ = false;
  Timestamp t_last_ns_ = 0;
  double height_m_ = 0.0;
  double rate_mps_ = 0.0;
  double floor_elevation_m_ = 0.0;
  int pending_count_ = 0;
  Timestamp t_pending_ns_ = 0;
  double pending_height_m_ = 0.0;
};

}  // namespace mavis::vo
