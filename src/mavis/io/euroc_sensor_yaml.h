#pragma once

// Reader of the sensor.yaml of an EuRoC/ASL sensor folder into typed calibration:
//   every sensor: sensor_type, comment, T_BS (4x4 row-major, T_body_sensor; the rotation must be
//                 orthonormal to 1e-6), rate_hz where stated;
//   camera:       resolution, camera_model, intrinsics (fu fv cu cv), distortion_model,
//                 distortion_coefficients -> CameraCalibration (camera from CreateCamera);
//   imu:          gyroscope/accelerometer noise density and random walk -> ImuCalibration;
//   depth:        the camera keys plus depth_scale (PNG value per metre, > 0) -> CameraCalibration;
//   range, altimeter, navdata: T_BS and rate_hz only.
// EuRoC files start with the OpenCV directive "%YAML:1.0", which yaml-cpp rejects; it is blanked
// before parsing so that line numbers stay those of the file. Numbers are parsed strictly
// (no NaN/inf). Errors read "sensor.yaml:LINE: what is wrong" (line 0 = missing key).

#include <filesystem>
#include <string>

#include "mavis/geometry/se3.h"
#include "mavis/io/dataset_issue.h"
#include "mavis/sensors/calibration.h"

namespace mavis::io {

// kRange (sonar), kAltitude (altimeter), kNavdata (onboard velocity) and kDepth (16-bit depth
// images beside a camera) are mavis extensions of the layout (docs/io.md), written by the
// simulator's export.
enum class EurocSensorKind {
  kCamera,
  kImu,
  kPosition,
  kGroundTruth,
  kRange,
  kAltitude,
  kNavdata,
  kDepth,
  kOther
};

// "camera", "imu", "position", "ground truth", "range", "altitude", "navdata", "depth", "other".
const char* EurocSensorKindName(EurocSensorKind kind);

// The kind a folder name implies: *_depth depth (checked first: cam0_depth is not a camera),
// cam* camera, imu* imu, leica* position, state_groundtruth_estimate* ground truth, sonar* range,
// altimeter* altitude, navdata* navdata; anything else kOther.
EurocSensorKind EurocSensorKindFromName(const std::string& folder_name);

struct EurocSensorYaml {
  std::string name;  // the sensor folder's name, e.g. "cam0"
  // From sensor_type (camera, imu, position, visual-inertial, range, altimeter, navdata, depth),
  // else from the folder name.
  EurocSensorKind kind = EurocSensorKind::kOther;
  std::string sensor_type;  // as written
  std::string comment;
  SE3d T_body_sensor;        // T_BS; identity when the file has none (kOther only)
  double rate_hz = 0.0;      // 0 when the file states none
  CameraCalibration camera;  // kCamera and kDepth; camera.camera stays null when the yaml was bad
  ImuCalibration imu;        // kImu only
  double depth_scale = 0.0;  // kDepth only: stored PNG value per metre (1000: millimetres)
};

// Reads `yaml` for the sensor folder `name`. Problems go to `log` (see IssueLog); in collecting
// mode every field is checked and the result holds what could be read.
EurocSensorYaml ReadEurocSensorYaml(const std::filesystem::path& yaml, const std::string& name,
                                    IssueLog& log);
// Throws InputError on the first problem.
EurocSensorYaml ReadEurocSensorYaml(const std::filesystem::path& yaml, const std::string& name);
// Parses yaml text already in memory; `yaml` only names the source in messages.
EurocSensorYaml ParseEurocSensorYaml(const std::string& text, const std::filesystem::path& yaml,
                                     const std::string& name, IssueLog& log);

// Shorthands that also require the file to describe the expected kind.
CameraCalibration ReadEurocCameraYaml(const std::filesystem::path& yaml,
                                      const std::string& name = "cam0");
ImuCalibration ReadEurocImuYaml(const std::filesystem::path& yaml,
                                const std::string& name = "imu0");

}  // namespace mavis::io
