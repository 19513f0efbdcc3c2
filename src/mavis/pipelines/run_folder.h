#pragma once

// The run folder of a VO flight or a dataset VO run (DESIGN.md section 2: every command writes
// its results in one):
//
//   out/estimate.tum      T_world_body of the estimate (TUM: seconds, x y z qx qy qz qw)
//   out/groundtruth.tum   T_world_body of the truth (flights; datasets with ground truth)
//   out/metrics.json      FlightMetrics (flight_metrics.h) or the dataset run's metrics
//   out/timing.csv        per camera frame: VO, KF (+ AHRS) and controller milliseconds
//   out/flight.csv        per control tick: estimate, truth, reference (flights)
//   out/frames.csv        per camera frame: VO status, quality, tracks, velocity, KF status
//   out/scenario.yaml     a copy of the scenario file (flights)
//   out/figures/*.png     scripts/plot_flight.py, when Python 3 with matplotlib is there
//
// Files are written whole; errors (a folder that cannot be created, a file that cannot be
// written) are InputError naming the path.

#include <filesystem>
#include <string>
#include <vector>

#include "mavis/pipelines/flight_metrics.h"
#include "mavis/pipelines/vo_flight.h"

namespace mavis::pipelines {

// Creates `out`. An existing non-empty folder is an error unless overwrite (then the files this
// module writes are replaced, others are left alone).
void PrepareRunFolder(const std::filesystem::path& out, bool overwrite);

void WriteTextFile(const std::filesystem::path& path, const std::string& text);

// A CSV field: as it is, or quoted (quotes doubled, newlines as spaces) when it holds a comma, a
// quote or a newline.
std::string CsvField(const std::string& text);

// The CSV tables of a flight (their header lines name the columns and units).
std::string FormatFlightCsv(const VoFlightResult& result);
std::string FormatFramesCsv(const std::vector<NavigatorFrame>& frames, Timestamp start_ns);
// Per frame: t_s, vo_ms, kf_ms, controller_ms (control ticks since the previous frame).
std::string FormatTimingCsv(const VoFlightResult& result);

// Writes every file of a flight but the figures. scenario_file may be empty (no copy).
void WriteFlightRun(const std::filesystem::path& out, const VoFlightResult& result,
                    const FlightMetrics& metrics, const std::filesystem::path& scenario_file);

struct FigureRun {
  bool ran = false;                            // the script ran and succeeded
  std::string message;                         // why not, or what was written
  std::vector<std::filesystem::path> figures;  // PNG files in out/figures afterwards
};

// Runs `python script out` (its output goes to out/figures/plot.log). Missing Python or script
// is not an error: the result says so.
FigureRun RunFigureScript(const std::filesystem::path& python, const std::filesystem::path& script,
                          const std::filesystem::path& out);

}  // namespace mavis::pipelines
