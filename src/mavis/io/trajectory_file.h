#pragma once

// Trajectory files in any of the formats mavis reads: TUM (`t tx ty tz qx qy qz qw`, seconds),
// EuRoC/ASL csv (`t_ns, px, py, pz, qw, qx, qy, qz, ...`, as in
// state_groundtruth_estimate0/data.csv and OpenVINS' csv output) and KITTI odometry poses
// (12 values of a row-major 3x4 [R|t] per line, no stamps). Poses are T_world_x for whatever frame
// x the producer used; stamps are int64 ns.

#include <filesystem>
#include <string>

#include "mavis/geometry/trajectory.h"

namespace mavis::io {

enum class TrajectoryFormat { kAuto, kTum, kEurocCsv, kKitti };

// "auto", "tum", "euroc", "kitti".
const char* TrajectoryFormatName(TrajectoryFormat format);
// Parses the names above (and "csv" for EuRoC); throws UserError on anything else.
TrajectoryFormat ParseTrajectoryFormat(const std::string& name);

// What ReadTrajectoryFile found besides the poses.
struct TrajectoryFileInfo {
  Trajectory trajectory;
  TrajectoryFormat format = TrajectoryFormat::kAuto;  // the format actually read, never kAuto
  std::string note;  // set when KITTI stamps were made up (no times file) or the times file was
                     // longer than the poses
};

// Detects the format from the first data line when `format` is kAuto: commas and >= 8 columns
// -> EuRoC csv; 8 whitespace-separated columns -> TUM; 12 -> KITTI. KITTI poses take their stamps
// from `kitti_times` (times.txt, one value in seconds per line) when given, else index * 0.1 s,
// which is logged as a warning (and returned as `note` by ReadTrajectoryFile).
// Stamps must strictly increase (for TUM files that repeat stamps, call ReadTumTrajectory with
// drop_duplicate_stamps). Throws InputError "path:line: ..." on any malformed line.
TrajectoryFileInfo ReadTrajectoryFile(const std::filesystem::path& path,
                                      TrajectoryFormat format = TrajectoryFormat::kAuto,
                                      const std::filesystem::path& kitti_times = {});

Trajectory ReadTrajectory(const std::filesystem::path& path,
                          TrajectoryFormat format = TrajectoryFormat::kAuto,
                          const std::filesystem::path& kitti_times = {});

// Writes `trajectory` in `format`; kAuto picks by extension: .csv -> EuRoC, anything else -> TUM.
// KITTI keeps only the poses (write the stamps separately with WriteKittiTimes).
void WriteTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                     TrajectoryFormat format);

}  // namespace mavis::io
