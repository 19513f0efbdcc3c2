#pragma once

// Gyro integration between two camera frames (the de-rotation of thesis chapter 3) and the
// accelerometer tilt used when the caller has no attitude estimate.
//
// IntegrateGyro: the body rotation R_b1_b2 from time t1 to t2 (p_b1 = R_b1_b2 p_b2), from
// gyro samples omega_body (rad/s, body = IMU frame) minus a bias. The rate is taken piecewise
// linear between samples and held before the first and after the last; each piece is
// integrated with the exponential map of its mean rate (exact for a constant rate).
//
// TiltFromAccelerometer: R_level_body (roll and pitch, no yaw) from the mean specific force.
// Correct only when the vehicle is not accelerating (hover, constant velocity); in a turn or
// while speeding up it is biased by a/g radians, which is why FlowOdometry prefers the
// caller's attitude.

#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/so3.h"
#include "mavis/sensors/measurement.h"

namespace mavis::vo {

struct GyroIntegration {
  bool ok = false;
  std::string message;  // why not, when !ok
  SO3d R_b1_b2;
  int num_samples = 0;     // samples inside [t1, t2]
  double max_gap_s = 0.0;  // longest stretch of [t1, t2] without a sample at its ends
};

// `samples` must be sorted by time (MAVIS_CHECK). Not ok when t2 < t1, when no sample lies
// within max_gap_s of the interval, or when [t1, t2] has a gap longer than max_gap_s.
GyroIntegration IntegrateGyro(std::span<const ImuSample> samples, Timestamp t1_ns, Timestamp t2_ns,
                              const Eigen::Vector3d& gyro_bias, double max_gap_s);

// Roll and pitch of the body (R_level_body = Ry(pitch) Rx(roll)) from the mean accel_body of
// the samples; nullopt when there are none or the mean is far from 1 g (> 30 %).
std::optional<SO3d> TiltFromAccelerometer(std::span<const ImuSample> samples);

// The yaw-free part of an attitude: R_level_body with the same roll and pitch as R_world_body
// (ZYX Euler angles), so that R_world_body = Rz(yaw) R_level_body.
SO3d LevelFromAttitude(const SO3d& R_world_body);

}  // namespace mavis::vo
