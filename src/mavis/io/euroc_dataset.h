#pragma once

// EurocDataset: every stream of one vehicle's folder of an EuRoC/ASL dataset
// (mav0/<sensor>/{sensor.yaml, data.csv, data/}), with typed calibration. Opened on the dataset
// root (reading its mav0/, or EurocReaderOptions::mav_folder: mav1, ... for the simulator's
// multi-vehicle exports) or on a mav folder itself. Sensor folders are found by listing the mav
// folder and recognised by sensor.yaml's sensor_type (else by name: cam*, imu*, leica*,
// state_groundtruth_estimate*, and mavis' sonar*, altimeter*, navdata*, *_depth); others are
// listed in other_sensors and not read.
//
// Policy (STYLE.md section 5): anything malformed is an InputError naming file:line. Two things
// are tolerated and reported in `warnings` (and logged): a camera data.csv row whose image file
// does not exist is dropped (the shared V1_01 micro sample lists 4 such rows at the end of cam1),
// and a non-camera sensor folder with sensor.yaml but no data.csv gives an empty stream. A depth
// row whose PNG is missing is an error: depth folders are mavis' own, with no legacy to excuse.
// Images are not read here: LoadImage / LoadDepth read them when asked.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"
#include "mavis/io/dataset_issue.h"
#include "mavis/io/euroc_csv.h"
#include "mavis/sensors/calibration.h"
#include "mavis/sensors/measurement.h"

namespace mavis::io {

enum class ImageReadMode {
  kGrayscale,  // 8-bit grey (cv::IMREAD_GRAYSCALE), what the vision code expects
  kUnchanged,  // as stored (cv::IMREAD_UNCHANGED), e.g. 16-bit or colour
};

struct EurocImageRef {
  Timestamp t_ns = 0;
  std::filesystem::path image_path;  // mav0/camN/data/<filename>
};

struct EurocCameraStream {
  std::string name;      // folder name, "cam0"
  int camera_index = 0;  // ImageFrame::camera_index: the folder's number (cam1 -> 1)
  CameraCalibration calibration;
  std::filesystem::path csv;
  std::vector<EurocImageRef> frames;
  std::vector<std::int64_t> csv_lines;  // line of frames[i] in csv

  // Reads frames[i]; throws InputError naming the image and its csv line when the image is
  // missing or cannot be decoded.
  cv::Mat LoadImage(std::size_t i, ImageReadMode mode = ImageReadMode::kGrayscale) const;
  ImageFrame LoadFrame(std::size_t i, ImageReadMode mode = ImageReadMode::kGrayscale) const;
};

struct EurocImuStream {
  std::string name;  // "imu0"
  ImuCalibration calibration;
  std::filesystem::path csv;
  std::vector<ImuSample> samples;
  std::vector<std::int64_t> csv_lines;
};

struct EurocPositionStream {
  std::string name;  // "leica0"
  SE3d T_body_sensor;
  double rate_hz = 0.0;  // 0 when sensor.yaml states none
  std::filesystem::path csv;
  std::vector<PositionSample> samples;
  std::vector<std::int64_t> csv_lines;
};

struct EurocGroundTruthStream {
  std::string name;  // "state_groundtruth_estimate0"
  SE3d T_body_sensor;
  double rate_hz = 0.0;
  std::filesystem::path csv;
  std::vector<GroundTruthSample> samples;  // T_world_body of the body (IMU) frame
  std::vector<std::int64_t> csv_lines;
};

// sonar*: ranges along the sensor's axis (RangeSample; valid = false for a dropout).
struct EurocRangeStream {
  std::string name;  // "sonar0"
  SE3d T_body_sensor;
  double rate_hz = 0.0;  // 0 when sensor.yaml states none
  std::filesystem::path csv;
  std::vector<RangeSample> samples;
  std::vector<std::int64_t> csv_lines;
};

// altimeter*: altitude above the take-off point, m, z up.
struct EurocAltitudeStream {
  std::string name;  // "altimeter0"
  SE3d T_body_sensor;
  double rate_hz = 0.0;
  std::filesystem::path csv;
  std::vector<AltitudeSample> samples;
  std::vector<std::int64_t> csv_lines;
};

// navdata*: onboard velocity (heading frame, m/s), attitude (rad) and altitude (m).
struct EurocNavdataStream {
  std::string name;  // "navdata0"
  SE3d T_body_sensor;
  double rate_hz = 0.0;
  std::filesystem::path csv;
  std::vector<NavdataSample> samples;
  std::vector<std::int64_t> csv_lines;
};

// <cam>_depth: z-depth images (distance along the optical axis) of a camera, stored as 16-bit
// PNG holding round(z_m * depth_scale), 0 for no depth.
struct EurocDepthStream {
  std::string name;               // folder name, "cam0_depth"
  SE3d T_body_sensor;             // = calibration.T_body_cam
  double rate_hz = 0.0;           // = calibration.rate_hz
  CameraCalibration calibration;  // intrinsics of the depth images (calibration.name = name)
  double depth_scale = 1000.0;    // PNG value per metre
  std::filesystem::path csv;
  std::vector<EurocImageRef> frames;
  std::vector<std::int64_t> csv_lines;

  // frames[i] in metres (CV_32FC1, 0 = no depth). Throws InputError naming the image and its csv
  // line when it is missing, cannot be decoded or is not single-channel 16-bit.
  cv::Mat LoadDepth(std::size_t i) const;
  // frames[i] as stored (CV_16UC1), same checks.
  cv::Mat LoadDepthRaw(std::size_t i) const;
};

struct EurocDataset {
  std::filesystem::path mav0_dir;          // the mav folder read (mav0, mav1, ...)
  std::vector<EurocCameraStream> cameras;  // in folder order: cam0, cam1, ..., cam10
  std::vector<EurocImuStream> imus;
  std::vector<EurocPositionStream> positions;
  std::vector<EurocGroundTruthStream> ground_truths;
  std::vector<EurocRangeStream> ranges;
  std::vector<EurocAltitudeStream> altitudes;
  std::vector<EurocNavdataStream> navdata;
  std::vector<EurocDepthStream> depth_cameras;
  std::vector<std::string> other_sensors;  // sensor folders of a kind mavis does not read
  std::vector<DatasetIssue> warnings;      // tolerated problems (dropped rows, empty streams)

  const EurocCameraStream* FindCamera(std::string_view name) const;  // null when absent
  const EurocImuStream* FindImu(std::string_view name) const;
  const EurocGroundTruthStream* FindGroundTruth(std::string_view name) const;
  const EurocRangeStream* FindRange(std::string_view name) const;
  const EurocAltitudeStream* FindAltitude(std::string_view name) const;
  const EurocNavdataStream* FindNavdata(std::string_view name) const;
  const EurocDepthStream* FindDepthCamera(std::string_view name) const;
  // Every stream's folder name: cameras, imus, positions, ground truths, ranges, altitudes,
  // navdata, depth cameras.
  std::vector<std::string> StreamNames() const;
  // The cameras with a calibration and the first IMU; throws InputError without an IMU.
  RigCalibration Rig() const;
};

struct EurocReaderOptions {
  std::vector<std::string> skip_sensors = {};  // folder names not read at all, e.g. "leica0"
  bool drop_missing_images = true;             // false: a row whose image is missing is an error
  // The vehicle folder read when the path is a dataset root; ignored when the path is a mav
  // folder itself.
  std::string mav_folder = "mav0";

  void Check() const;
};

// `path` is the dataset root holding mav0/ (options.mav_folder), or a mav folder itself (any
// folder whose subfolders have sensor.yaml or data.csv). Throws InputError on the first problem;
// tolerated ones are in the result's `warnings`.
EurocDataset ReadEurocDataset(const std::filesystem::path& path,
                              const EurocReaderOptions& options = {});

// The same reading with problems reported to `log` (the result's `warnings` stay empty). In
// collecting mode the reading goes on after errors; CheckEurocDataset is built on this.
EurocDataset ReadEurocDataset(const std::filesystem::path& path, const EurocReaderOptions& options,
                              IssueLog& log);

// The mav0 folder of `path` (path/mav0, or path itself when it holds sensor folders).
std::filesystem::path FindEurocMav0(const std::filesystem::path& path);
// The same for any vehicle folder: path/<mav_folder>, or path itself when it holds sensor
// folders. Throws InputError naming the mav folders the root has when it lacks <mav_folder>.
std::filesystem::path FindEurocMavFolder(const std::filesystem::path& path,
                                         const std::string& mav_folder);

// The vehicle folders of a dataset root: its subfolders named mav<N> (N decimal digits), sorted
// by N (mav0, mav1, ..., mav10). Empty when there are none (e.g. `root` is a mav folder itself).
// Throws InputError when `root` is not a folder.
std::vector<std::filesystem::path> ListEurocMavFolders(const std::filesystem::path& root);

// Reads one image; errors name the image and where it is listed (csv:line).
cv::Mat LoadEurocImage(const std::filesystem::path& image, ImageReadMode mode,
                       const std::filesystem::path& csv, std::int64_t csv_line);

}  // namespace mavis::io
