#pragma once

// The Measurement stream of DESIGN.md section 2: every source (dataset player, simulator)
// produces these types, merged in timestamp order; every estimator consumes them. Frames and
// units are in the field names (docs/conventions.md).

#include <cstdint>
#include <string>
#include <variant>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"

namespace mavis {

// One camera image. `image` is 8-bit grey (CV_8UC1) unless a producer documents otherwise.
struct ImageFrame {
  Timestamp t_ns = 0;    // mid-exposure time
  int camera_index = 0;  // 0 for cam0, 1 for cam1, ...
  cv::Mat image;
};

struct ImuSample {
  Timestamp t_ns = 0;
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();  // gyro rate, rad/s, in the IMU frame
  Eigen::Vector3d accel_body = Eigen::Vector3d::Zero();  // specific force, m/s^2, IMU frame
};

// A sonar (ultrasonic) range along the sensor's axis; valid = false for a dropout/no echo.
struct RangeSample {
  Timestamp t_ns = 0;
  double range_m = 0.0;
  bool valid = true;
};

// A barometric or other altitude above the take-off point, metres, z up.
struct AltitudeSample {
  Timestamp t_ns = 0;
  double altitude_m = 0.0;
};

// Onboard velocity of toy drones (AR.Drone "navdata"): horizontal velocity in the body frame
// and the drone's own attitude estimate.
struct NavdataSample {
  Timestamp t_ns = 0;
  // Horizontal velocity in the heading frame (body yawed into the horizontal plane), z = 0,
  // as AR.Drone navdata and tum_ardrone report it; m/s.
  Eigen::Vector3d v_body = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();  // roll, pitch, yaw
  double altitude_m = 0.0;
};

// A position fix of a tracked point on the vehicle (EuRoC leica0: the prism), in the tracker's
// world frame.
struct PositionSample {
  Timestamp t_ns = 0;
  Eigen::Vector3d p_world_sensor = Eigen::Vector3d::Zero();  // m
};

// Ground truth of the body (IMU) frame, as EuRoC's state_groundtruth_estimate0.
struct GroundTruthSample {
  Timestamp t_ns = 0;
  SE3d T_world_body;
  Eigen::Vector3d v_world_body = Eigen::Vector3d::Zero();  // m/s, in world
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();     // rad/s
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();    // m/s^2
};

using Measurement = std::variant<ImageFrame, ImuSample, RangeSample, AltitudeSample, NavdataSample,
                                 PositionSample, GroundTruthSample>;

inline Timestamp TimestampOf(const Measurement& m) {
  return std::visit([](const auto& x) { return x.t_ns; }, m);
}

}  // namespace mavis
