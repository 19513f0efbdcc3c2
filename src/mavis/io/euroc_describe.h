#pragma once

// DescribeEurocDataset: what an EuRoC dataset holds, for `mavis dataset info` and for people
// deciding whether a sequence fits an experiment: per stream the sample count, start and end,
// duration, measured against declared rate, gaps, and a one-line calibration summary.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "mavis/base/timestamp.h"
#include "mavis/io/dataset_issue.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/euroc_sensor_yaml.h"

namespace mavis::io {

// Timing of one stream of strictly increasing stamps.
struct StreamTiming {
  std::size_t count = 0;
  Timestamp start_ns = 0;
  Timestamp end_ns = 0;
  double duration_s = 0.0;
  double declared_rate_hz = 0.0;  // from sensor.yaml; 0 when none
  double measured_rate_hz = 0.0;  // (count - 1) / duration; 0 for fewer than 2 samples
  double period_s = 0.0;          // 1 / declared rate, else the median interval
  double max_interval_s = 0.0;    // longest interval between consecutive samples
  // Indices i where t[i] - t[i-1] exceeds gap_periods * period_s.
  std::vector<std::size_t> gap_indices;
};

StreamTiming ComputeStreamTiming(const std::vector<Timestamp>& stamps, double declared_rate_hz,
                                 double gap_periods = 1.5);

struct EurocStreamDescription {
  std::string name;
  EurocSensorKind kind = EurocSensorKind::kOther;
  StreamTiming timing;
  std::string calibration;  // one line: model, resolution, intrinsics, noise, T_BS
};

struct EurocDescription {
  std::filesystem::path mav0_dir;
  std::vector<EurocStreamDescription> streams;
  std::vector<std::string> other_sensors;
  std::vector<DatasetIssue> warnings;
  Timestamp start_ns = 0;  // over all non-empty streams
  Timestamp end_ns = 0;

  // The multi-line text `mavis dataset info` prints.
  std::string ToText() const;
};

EurocDescription DescribeEurocDataset(const EurocDataset& dataset, double gap_periods = 1.5);
// Reads the dataset first (throws InputError when it cannot be read; `dataset check` lists why).
EurocDescription DescribeEurocDataset(const std::filesystem::path& path, double gap_periods = 1.5);

}  // namespace mavis::io
