#pragma once

// Small synthetic EuRoC datasets for the io tests: the text of each file (so that a test can
// break one line of it), a writer of a complete folder with tiny images, and a writer of a
// vehicle folder with mavis' extra streams (sonar, altimeter, navdata, depth) as the simulator's
// export makes them.

#include <cstdint>
#include <filesystem>
#include <string>

#include "mavis/base/timestamp.h"
#include "mavis/sensors/calibration.h"

namespace mavis::io::testing {

inline constexpr Timestamp kT0 = 1403715273262142976;     // first stamp of EuRoC V1_01
inline constexpr Timestamp kCameraPeriodNs = 50'000'000;  // 20 Hz
inline constexpr Timestamp kImuPeriodNs = 5'000'000;      // 200 Hz

std::string CameraYamlText(const std::string& camera_model = "pinhole",
                           const std::string& distortion_model = "radial-tangential",
                           int width = 16, int height = 12);
// T_BS of cam0 in EuRoC's sensor.yaml (a rotation about z by ~90 deg plus a small tilt).
std::string ImuYamlText();
std::string GroundTruthYamlText();

std::string CameraCsvText(int num_frames, Timestamp t0 = kT0, Timestamp dt = kCameraPeriodNs);
// Sample i: omega = (0.001 i, -0.002 i, 0.5), accel = (9.81, 0.01 i, -0.1).
std::string ImuCsvText(int num_samples, Timestamp t0 = kT0, Timestamp dt = kImuPeriodNs);
// Sample i: p = (0.01 i, 2, 1), q = identity, v = (0.2, 0, 0), biases small.
std::string GroundTruthCsvText(int num_samples, Timestamp t0 = kT0, Timestamp dt = kImuPeriodNs);

struct SmallEurocSpec {
  int num_frames = 10;        // per camera, 20 Hz
  int num_imu = 100;          // 200 Hz, from kT0
  int num_ground_truth = 50;  // 200 Hz, from kT0 + 1 ms
  bool stereo = true;         // cam1 beside cam0
  int width = 16;
  int height = 12;
};

// Writes dir/mav0/{cam0,cam1,imu0,state_groundtruth_estimate0} (dir is emptied first). Image k
// of camera c is a CV_8UC1 width x height image filled with 10 * c + k.
std::filesystem::path WriteSmallEuroc(const std::filesystem::path& dir,
                                      const SmallEurocSpec& spec = {});

// Writes `text` to `path`, creating folders.
void WriteText(const std::filesystem::path& path, const std::string& text);
// Replaces line `line_no` (1-based) of a text file.
void ReplaceLine(const std::filesystem::path& path, int line_no, const std::string& text);

// A 16x12 pinhole-radtan camera named `name` at a fixed T_body_cam, 20 Hz.
CameraCalibration SmallCamera(const std::string& name = "cam0");

inline constexpr Timestamp kRangePeriodNs = 40'000'000;     // 25 Hz
inline constexpr Timestamp kAltitudePeriodNs = 20'000'000;  // 50 Hz
inline constexpr Timestamp kNavdataPeriodNs = 100'000'000;  // 10 Hz

// Writes root/<mav_folder> with EurocWriter, 0.4 s from kT0, every stream starting at kT0:
//   cam0 (8 frames, image k filled with 10 k + offset), cam0_depth (8 frames; pixel (r, c) of
//   frame k at 1 + 0.01 (16 r + c) + 0.1 k + offset m), imu0 (80), sonar0 (10; sample i has range
//   1 + 0.1 i + offset m, and i = 3, 7 are dropouts), altimeter0 (20; 2 + 0.05 i + offset m),
//   navdata0 (4; v = (0.1 i, -0.2, 0), rpy = (0.01, 0.02, 0.3 i), altitude = 2 + offset).
// `offset` tells vehicles apart. Data lines of sample i are line i + 2 of each data.csv.
std::filesystem::path WriteExtendedEuroc(const std::filesystem::path& root,
                                         const std::string& mav_folder = "mav0",
                                         double offset = 0.0);

}  // namespace mavis::io::testing
