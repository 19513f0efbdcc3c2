#pragma once

// TUM RGB-D trajectory files: one pose per line, `timestamp tx ty tz qx qy qz qw`, space
// separated, timestamp in seconds, '#' starts a comment line. Each line holds T_world_x (x is the
// camera or body frame the producer states); the quaternion is Hamilton, w last.

#include <filesystem>
#include <string>

#include "mavis/geometry/trajectory.h"

namespace mavis::io {

struct TumReadOptions {
  // Strict by default: a repeated stamp is an error. Some published files repeat a few stamps
  // (evo's fr2_desk_groundtruth.txt once, V102.txt four times); true keeps the first pose of each
  // stamp and logs the dropped lines.
  bool drop_duplicate_stamps = false;
};

struct TumWriteOptions {
  int time_decimals = 9;     // 9 keeps every nanosecond; TUM's own tools print 4 or 6
  std::string comment = {};  // written as "# " lines at the top when not empty

  void Check() const;  // time_decimals in [0, 9]
};

// Throws InputError "path:line: ..." for a wrong field count, a value that is not a finite
// number, a stamp not after the previous one, or a quaternion whose norm is off by more than
// 1e-3 (smaller deviations are normalised away). Stamps are converted exactly to ns.
Trajectory ReadTumTrajectory(const std::filesystem::path& path, const TumReadOptions& options = {});

// Writes stamps with options.time_decimals decimals (rounded to the nearest) and pose values in
// the shortest form that reads back to the same double.
void WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                        const TumWriteOptions& options = {});

// The text WriteTumTrajectory writes, for callers that stream or hash it.
std::string FormatTumTrajectory(const Trajectory& trajectory, const TumWriteOptions& options = {});

}  // namespace mavis::io
