#pragma once

// SensorPlayer: replays the streams of an EuRoC dataset as one time-ordered Measurement stream
// (DESIGN.md section 2), the way the simulator produces them: IMU samples, camera frames
// (ImageFrame, image read only when the frame is emitted), position fixes (leica0), ground
// truth, and mavis' sonar ranges (RangeSample), altitudes (AltitudeSample) and navdata
// (NavdataSample). Depth folders are not played (no Measurement type carries depth); their
// names may still be in skip_streams.
//
// Order: by timestamp; at equal stamps IMU, ground truth, positions, ranges, altitudes, navdata,
// then cameras (so an estimator has the IMU and the sonar up to a frame when the frame arrives),
// then by the stream's order in the dataset (cam0 before cam1). The window is [start, stop):
// start and stop are absolute stamps or offsets in seconds from the first stamp of the played
// streams.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mavis/base/timestamp.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/sensors/measurement.h"

namespace mavis::io {

struct SensorPlayerOptions {
  double start_offset_s = 0.0;                 // start, seconds after the first stamp
  std::optional<Timestamp> start_ns = {};      // absolute start; overrides start_offset_s
  std::optional<double> stop_offset_s = {};    // stop (exclusive), seconds after the first stamp
  std::optional<Timestamp> stop_ns = {};       // absolute stop (exclusive); overrides stop_offset_s
  std::vector<std::string> skip_streams = {};  // stream (folder) names not played, e.g. "cam1"
  bool load_images = true;                     // false: frames come with an empty image
  ImageReadMode image_mode = ImageReadMode::kGrayscale;

  void Check() const;  // offsets in [0, 1e9] s, stop offset > start offset
};

class SensorPlayer {
 public:
  // Throws InvalidOptions for a skip_streams name the dataset does not have.
  explicit SensorPlayer(std::shared_ptr<const EurocDataset> dataset,
                        const SensorPlayerOptions& options = {});

  // The next measurement in time order, or nullopt at the end of the window. Throws InputError
  // when an image is missing or cannot be decoded.
  std::optional<Measurement> Next();
  // The stamp Next() would return, without reading anything.
  std::optional<Timestamp> PeekTimestamp() const;

  // First stamp of the played streams (0 when they are all empty) and the window [start, stop).
  Timestamp first_ns() const { return first_ns_; }
  Timestamp start_ns() const { return start_ns_; }
  Timestamp stop_ns() const { return stop_ns_; }
  std::size_t num_emitted() const { return num_emitted_; }
  std::size_t num_remaining() const;
  const EurocDataset& dataset() const { return *dataset_; }

 private:
  // Value = rank at equal stamps.
  enum class Kind {
    kImu = 0,
    kGroundTruth = 1,
    kPosition = 2,
    kRange = 3,
    kAltitude = 4,
    kNavdata = 5,
    kCamera = 6
  };
  struct Cursor {
    Kind kind;
    std::size_t stream = 0;  // index into the dataset's vector of that kind
    std::size_t next = 0;
    std::size_t end = 0;
  };

  Timestamp StampAt(const Cursor& c, std::size_t i) const;
  std::size_t StreamSize(const Cursor& c) const;
  // Index of the cursor to emit next; npos at the end.
  std::size_t NextCursor() const;

  std::shared_ptr<const EurocDataset> dataset_;
  SensorPlayerOptions options_;
  std::vector<Cursor> cursors_;
  Timestamp first_ns_ = 0;
  Timestamp start_ns_ = 0;
  Timestamp stop_ns_ = 0;
  std::size_t num_emitted_ = 0;
};

}  // namespace mavis::io
