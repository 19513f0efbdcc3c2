#pragma once

// EurocWriter: writes measurement streams in the EuRoC/ASL layout that ReadEurocDataset reads:
//   root/mav0/<sensor>/sensor.yaml   ("%YAML:1.0" header, T_BS row-major, calibration)
//   root/mav0/<sensor>/data.csv      (EuRoC headers and columns, stamps in ns)
//   root/mav0/camN/data/<t_ns>.png   (images as given: 8- or 16-bit, grey or colour)
// Numbers are written with the shortest representation that reads back exactly, so a written
// dataset reads back bit for bit (rotations up to the quaternion/matrix round trip, ~1e-16).
// Streams are written as they come (nothing is buffered but the open files): a simulator can
// export a long run frame by frame.

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"
#include "mavis/io/euroc_csv.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/euroc_sensor_yaml.h"
#include "mavis/sensors/calibration.h"
#include "mavis/sensors/measurement.h"

namespace mavis::io {

struct EurocWriterOptions {
  bool overwrite = false;  // false: a sensor folder that already has a data.csv is an error

  void Check() const {}
};

class EurocWriter {
 public:
  // Creates root/mav0. Throws InputError when a folder cannot be created.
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

  // Appends m to its stream: an ImageFrame to the camera of its camera_index, an ImuSample or a
  // GroundTruthSample to the (single) stream of that kind. Returns false for the types EuRoC has
  // no folder for (range, altitude, navdata). Stamps must increase strictly per stream.
  bool Write(const Measurement& m);
  // Appends to the named stream (for datasets with several IMUs or ground-truth streams).
  void Write(const std::string& sensor, const Measurement& m);
  void WritePosition(const std::string& sensor, const PositionSample& sample);

  // Flushes and closes every data.csv; throws InputError when a write failed. The destructor
  // closes too but cannot report errors.
  void Close();

  const std::filesystem::path& mav0_dir() const { return mav0_dir_; }

 private:
  struct Sensor;
  Sensor& AddSensor(const std::string& name, EurocSensorKind kind, const std::string& yaml,
                    const std::string& csv_header);
  Sensor& Find(const std::string& name);
  Sensor& FindSingle(EurocSensorKind kind);
  void Append(Sensor& sensor, const Measurement& m);

  std::filesystem::path mav0_dir_;
  EurocWriterOptions options_;
  std::vector<std::unique_ptr<Sensor>> sensors_;
  std::map<int, Sensor*> cameras_by_index_;
};

// Writes a whole dataset (images re-encoded as PNG, read as stored) under root/mav0.
void WriteEurocDataset(const std::filesystem::path& root, const EurocDataset& dataset,
                       const EurocWriterOptions& options = {});

}  // namespace mavis::io
