#pragma once

// Kalibr calibration files.
//
// camchain.yaml (kalibr_calibrate_cameras / kalibr_calibrate_imu_camera):
//   cam0:
//     camera_model: pinhole
//     distortion_model: radtan          # or equidistant, none
//     intrinsics: [fu, fv, cu, cv]      # pixels
//     distortion_coeffs: [k1, k2, p1, p2]
//     resolution: [width, height]
//     T_cam_imu: 4x4 nested lists       # IMU -> this camera (p_cam = T_cam_imu p_imu)
//     T_cn_cnm1: 4x4 nested lists       # camera n-1 -> camera n (cam1 and later)
//     timeshift_cam_imu: 0.0            # seconds, t_imu = t_cam + shift
//     rostopic: /cam0/image_raw
// Cameras become CameraCalibration with body = IMU, T_body_cam = T_cam_imu^-1. A camera without
// T_cam_imu chains T_cn_cnm1 from the previous camera; a camchain with no T_cam_imu at all (a
// camera-only calibration) takes body = cam0.
//
// imu.yaml: an `imu0:` map (or the same keys at top level, as in Kalibr's input imu.yaml) with
// accelerometer_noise_density, accelerometer_random_walk, gyroscope_noise_density,
// gyroscope_random_walk, update_rate and optionally T_i_b (body -> IMU, p_imu = T_i_b p_body).
//
// Every error is an InputError "file:line: what", with the 1-based line of the offending node.

#include <filesystem>
#include <vector>

#include "mavis/sensors/calibration.h"

namespace mavis::io {

std::vector<CameraCalibration> ReadKalibrCamchain(const std::filesystem::path& path);
ImuCalibration ReadKalibrImu(const std::filesystem::path& path);
// Cameras of `camchain` and, when `imu_yaml` is not empty, the IMU of `imu_yaml`.
RigCalibration ReadKalibrRig(const std::filesystem::path& camchain,
                             const std::filesystem::path& imu_yaml = {});

// Writes cam0.. in order with T_cam_imu = T_body_cam^-1 and T_cn_cnm1 for cam1 and later.
// rate_hz is not a camchain field and is not written; rostopic is /<name>/image_raw.
void WriteKalibrCamchain(const std::filesystem::path& path,
                         const std::vector<CameraCalibration>& cameras);
void WriteKalibrImu(const std::filesystem::path& path, const ImuCalibration& imu);

}  // namespace mavis::io
