#pragma once

// EurocDataset: every stream of an EuRoC/ASL dataset folder (mav0/<sensor>/{sensor.yaml,
// data.csv, data/}), with typed calibration. Opened on the folder holding mav0/ or on mav0
// itself. Sensor folders are found by listing mav0 and recognised by sensor.yaml's sensor_type
// (else by name: cam*, imu*, leica*, state_groundtruth_estimate*); others are listed in
// other_sensors and not read.
//
// Policy (STYLE.md section 5): anything malformed is an InputError naming file:line. Two things
// are tolerated and reported in `warnings` (and logged): a data.csv row whose image file does not
// exist is dropped (the shared V1_01 micro sample lists 4 such rows at the end of cam1), and a
// non-camera sensor folder with sensor.yaml but no data.csv gives an empty stream. Images are not
// read here: LoadImage reads them when asked.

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

struct EurocDataset {
  std::filesystem::path mav0_dir;
  std::vector<EurocCameraStream> cameras;  // in folder order: cam0, cam1, ..., cam10
  std::vector<EurocImuStream> imus;
  std::vector<EurocPositionStream> positions;
  std::vector<EurocGroundTruthStream> ground_truths;
  std::vector<std::string> other_sensors;  // sensor folders of a kind mavis does not read
  std::vector<DatasetIssue> warnings;      // tolerated problems (dropped rows, empty streams)

  const EurocCameraStream* FindCamera(std::string_view name) const;  // null when absent
  const EurocImuStream* FindImu(std::string_view name) const;
  const EurocGroundTruthStream* FindGroundTruth(std::string_view name) const;
  // Every stream's folder name, cameras first, then imus, positions, ground truths.
  std::vector<std::string> StreamNames() const;
  // The cameras with a calibration and the first IMU; throws InputError without an IMU.
  RigCalibration Rig() const;
};

struct EurocReaderOptions {
  std::vector<std::string> skip_sensors = {};  // folder names not read at all, e.g. "leica0"
  bool drop_missing_images = true;             // false: a row whose image is missing is an error

  void Check() const;
};

// `path` is the dataset folder holding mav0/, or mav0 itself. Throws InputError on the first
// problem; tolerated ones are in the result's `warnings`.
EurocDataset ReadEurocDataset(const std::filesystem::path& path,
                              const EurocReaderOptions& options = {});

// The same reading with problems reported to `log` (the result's `warnings` stay empty). In
// collecting mode the reading goes on after errors; CheckEurocDataset is built on this.
EurocDataset ReadEurocDataset(const std::filesystem::path& path, const EurocReaderOptions& options,
                              IssueLog& log);

// The mav0 folder of `path` (path/mav0, or path itself when it holds sensor folders).
std::filesystem::path FindEurocMav0(const std::filesystem::path& path);

// Reads one image; errors name the image and where it is listed (csv:line).
cv::Mat LoadEurocImage(const std::filesystem::path& image, ImageReadMode mode,
                       const std::filesystem::path& csv, std::int64_t csv_line);

}  // namespace mavis::io
