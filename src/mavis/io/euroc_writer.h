#pragma once

// EurocWriter: writes measurement streams in the EuRoC/ASL layout that ReadEurocDataset reads:
//   root/mav0/<sensor>/sensor.yaml   ("%YAML:1.0" header, T_BS row-major, calibration)
//   root/mav0/<sensor>/data.csv      (EuRoC headers and columns, stamps in ns)
//   root/mav0/camN/data/<t_ns>.png   (images as given: 8- or 16-bit, grey or colour)
// plus mavis' extensions (docs/io.md): sonar*, altimeter*, navdata* (csv like imu0) and
// <cam>_depth/data/<t_ns>.png (16-bit depth, round(z_m * depth_scale)). The vehicle folder is
// EurocWriterOptions::mav_folder (mav0, mav1, ...: one writer per vehicle, same root).
// Numbers are written with the shortest representation that reads back exactly, so a written
// dataset reads back bit for bit (rotations up to the quaternion/matrix round trip, ~1e-16).
// Streams are written as they come (nothing is buffered but the open files): a simulator can
// export a long run frame by frame.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"
#include "mavis/io/euroc_csv.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/euroc_depth.h"
#include "mavis/io/euroc_sensor_yaml.h"
#include "mavis/sensors/calibration.h"
#include "mavis/sensors/measurement.h"

namespace mavis::io {

struct EurocWriterOptions {
  bool overwrite = false;  // false: a sensor folder that already has a data.csv is an error
  std::string mav_folder = "mav0";  // the vehicle folder under the root

  void Check() const;  // mav_folder is one plain folder name
};

class EurocWriter {
 public:
  // Creates root/<mav_folder>. Throws InputError when a folder cannot be created.
  explicit EurocWriter(const std::filesystem::path& root, const EurocWriterOptions& options = {});
  ~EurocWriter();
  EurocWriter(const EurocWriter&) = delete;
  EurocWriter& operator=(const EurocWriter&) = delete;

  // Declares a sensor: writes its sensor.yaml and the data.csv header. The folder is the
  // calibration's name (or `name`). Frames of camera_index k go to the camera added with k.
  void AddCamera(const CameraCalibration& calibration, int camera_index);
  void AddImu(const ImuCalibration& calibration);
  void AddGroundTruth(const std::string& name = "state_groundtruth_estimate0",
                      const SE3d& T_body_sensor = {}, double rate_hz = 0.0);
  void AddPositionSensor(const std::string& name = "leica0", const SE3d& T_body_sensor = {},
                         double rate_hz = 0.0);
  // rate_hz 0 writes no rate_hz key (the reader then measures the rate).
  void AddRangeSensor(const std::string& name = "sonar0", const SE3d& T_body_sensor = {},
                      double rate_hz = 0.0);
  void AddAltimeter(const std::string& name = "altimeter0", const SE3d& T_body_sensor = {},
                    double rate_hz = 0.0);
  void AddNavdata(const std::string& name = "navdata0", double rate_hz = 0.0);
  // The folder is calibration.name (e.g. "cam0_depth"; a *_depth name keeps the folder
  // recognisable without its sensor.yaml); calibration.camera gives the image size.
  void AddDepthCamera(const CameraCalibration& calibration,
                      double depth_scale = kEurocDefaultDepthScale);

  // Appends m to its stream: an ImageFrame to the camera of its camera_index; an ImuSample,
  // GroundTruthSample or PositionSample to the (single) stream of that kind; a RangeSample,
  // AltitudeSample or NavdataSample to the single stream of that kind, or returns false when no
  // stream of that kind was added. Several streams of the kind (name one) or a missing camera,
  // IMU, ground-truth or position stream are bugs (MAVIS_CHECK). Stamps must increase strictly
  // per stream and values must be finite (a range of an invalid sample is written as 0).
  bool Write(const Measurement& m);
  // Appends to the named stream (for datasets with several streams of a kind). A depth stream
  // takes an ImageFrame whose image is CV_16UC1, stored as given.
  void Write(const std::string& sensor, const Measurement& m);
  void WritePosition(const std::string& sensor, const PositionSample& sample);
  // Appends a depth image (CV_32FC1 metres, 0 or non-finite = no depth, the size of the
  // calibration's camera) to the depth stream `name` as data/<t_ns>.png.
  void WriteDepth(const std::string& name, Timestamp t_ns, const cv::Mat& depth_m);

  // Flushes and closes every data.csv; throws InputError when a write failed. The destructor
  // closes too but cannot report errors.
  void Close();

  // The vehicle folder, root/<mav_folder> (named mav0_dir for the single-vehicle past).
  const std::filesystem::path& mav0_dir() const { return mav0_dir_; }
  const std::filesystem::path& mav_dir() const { return mav0_dir_; }
  // Bytes of every file written so far (sensor.yaml, data.csv, images); csv bytes count when
  // written to the stream, before any flush.
  std::int64_t bytes_written() const { return bytes_written_; }

 private:
  struct Sensor;
  Sensor& AddSensor(const std::string& name, EurocSensorKind kind, const std::string& yaml,
                    const std::string& csv_header);
  Sensor& Find(const std::string& name);
  Sensor& FindSingle(EurocSensorKind kind);
  Sensor* FindSingleOrNull(EurocSensorKind kind);
  void Append(Sensor& sensor, const Measurement& m);
  void WritePng(Sensor& sensor, Timestamp t_ns, const cv::Mat& image);
  void AppendCsv(Sensor& sensor, const std::string& row);

  std::filesystem::path mav0_dir_;
  EurocWriterOptions options_;
  std::vector<std::unique_ptr<Sensor>> sensors_;
  std::map<int, Sensor*> cameras_by_index_;
  std::int64_t bytes_written_ = 0;
};

// Writes a whole dataset (images re-encoded as PNG, read as stored; depth PNGs copied value for
// value) under root/<options.mav_folder>.
void WriteEurocDataset(const std::filesystem::path& root, const EurocDataset& dataset,
                       const EurocWriterOptions& options = {});

}  // namespace mavis::io
