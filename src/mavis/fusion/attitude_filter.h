#pragma once

// AttitudeFilter: the attitude of a multirotor from its IMU alone, as the onboard AHRS of a micro
// quadrotor computes it (the attitude the ch. 3 velocity filter and the VO de-rotation need).
// A nonlinear complementary filter on SO(3) (Mahony, Hamel & Pflimlin, IEEE TAC 2008):
//
//   R' = R [omega_meas - b + k_p e]x,    b' = -k_i e,    e = f_meas/|f| x R^T e_z
//
// where e is the tilt error between the measured specific force direction and the one the
// estimate predicts for a vehicle that is not accelerating. The accelerometer only corrects
// roll and pitch (yaw is the gyro integral: without a magnetometer it is unobservable). When
// the caller knows the world acceleration (from the velocity filter), it is removed from the
// specific force first, so the tilt stays right while the vehicle accelerates. The correction is
// skipped when |f| is far from g (shocks, free fall, ground contact transients).
//
// Frames: R_world_body maps body (IMU) to world, world z up, gravity along -z. Times int64 ns.

#include <optional>
#include <string>

#include <Eigen/Core>

#include "mavis/base/constants.h"
#include "mavis/base/timestamp.h"
#include "mavis/fusion/filter_status.h"
#include "mavis/geometry/so3.h"
#include "mavis/sensors/measurement.h"

namespace mavis::fusion {

struct AttitudeFilterOptions {
  double kp_rad_s = 1.0;    // tilt-correction gain: time constant 1 / kp of the roll/pitch fusion
  double ki_rad_s2 = 0.05;  // gyro-bias integral gain (0: no bias estimation)
  double gravity_mps2 = kStandardGravity;
  // The accelerometer corrects only while | |f| - g | is below this share of g.
  double max_specific_force_deviation = 0.15;
  double max_gyro_bias_rad_s = 0.1;  // clamp of the bias estimate
  double max_dt_s = 0.1;             // a longer gap between samples: integrated as this, reported
  void Check() const;
};

struct AttitudeEstimate {
  Timestamp t_ns = 0;
  SO3d R_world_body;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   // rad/s, IMU frame
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();  // bias-corrected rate, rad/s
};

class AttitudeFilter {
 public:
  explicit AttitudeFilter(const AttitudeFilterOptions& options = {});

  // Starts at t_ns with the given attitude (e.g. level with a known yaw) and gyro bias.
  void Initialise(Timestamp t_ns, const SO3d& R_world_body,
                  const Eigen::Vector3d& gyro_bias = Eigen::Vector3d::Zero());
  // Starts level from the first accelerometer reading (roll and pitch from gravity, yaw given).
  void InitialiseFromAccelerometer(const ImuSample& imu, double yaw_rad = 0.0);

  // Integrates one IMU sample. a_world (m/s^2, world), when known, is the vehicle's acceleration
  // at the sample: it is removed from the specific force before the tilt correction.
  // Out-of-order, duplicate or non-finite samples are rejected and leave the state unchanged.
  FilterStatus Update(const ImuSample& imu,
                      const std::optional<Eigen::Vector3d>& a_world = std::nullopt);

  bool initialised() const { return initialised_; }
  const AttitudeEstimate& estimate() const { return estimate_; }
  const AttitudeFilterOptions& options() const { return options_; }

 private:
  AttitudeFilterOptions options_;
  AttitudeEstimate estimate_;
  bool initialised_ = false;
};

}  // namespace mavis::fusion
