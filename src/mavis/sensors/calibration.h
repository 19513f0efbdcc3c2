#pragma once

// Rig calibration: where each sensor sits on the body (T_body_sensor, EuRoC's T_BS) and its
// intrinsic model. The body frame is the IMU frame in EuRoC and Kalibr.

#include <memory>
#include <string>
#include <vector>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"

namespace mavis {

// Continuous-time IMU noise, Kalibr/EuRoC units.
struct ImuNoise {
  double gyro_noise_density = 1.6968e-4;  // rad/s/sqrt(Hz)
  double gyro_random_walk = 1.9393e-5;    // rad/s^2/sqrt(Hz)
  double accel_noise_density = 2.0e-3;    // m/s^2/sqrt(Hz)
  double accel_random_walk = 3.0e-3;      // m/s^3/sqrt(Hz)

  // Discrete-time standard deviations for samples at rate_hz: sigma_d = sigma_c * sqrt(rate).
  double GyroSigma(double rate_hz) const;
  double AccelSigma(double rate_hz) const;
  void Check() const;
};

struct CameraCalibration {
  std::string name = "cam0";
  std::shared_ptr<const CameraModel> camera;
  SE3d T_body_cam;
  double rate_hz = 20.0;
  double time_offset_s = 0.0;  // t_imu = t_cam + time_offset_s (Kalibr timeshift_cam_imu)
};

struct ImuCalibration {
  std::string name = "imu0";
  SE3d T_body_imu;
  double rate_hz = 200.0;
  ImuNoise noise;
};

struct RigCalibration {
  std::vector<CameraCalibration> cameras;
  ImuCalibration imu;
};

}  // namespace mavis
