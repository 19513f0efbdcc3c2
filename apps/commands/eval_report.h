#pragma once

// Running ATE/RPE and reporting them, shared by `mavis eval` and `mavis demo` so that both print
// and write exactly the same things: a table on stdout and, with an output folder,
//   <metric>.json            options, counts, alignment, statistics (nlohmann-json)
//   <metric>_errors.csv      t_s, translation_error_m, rotation_error_deg per pose (ATE) or pair
//   <metric>_reference.tum   the associated reference poses
//   <metric>_estimate.tum    the associated estimate poses after alignment (row k pairs row k)
//   <metric>.png             figure by scripts/plot_trajectory_eval.py, when python3/matplotlib
//                            are there (a warning otherwise: the metrics never depend on it)
// with <metric> = ate or rpe.

#include <filesystem>
#include <string>

#include "mavis/eval/ate.h"
#include "mavis/eval/rpe.h"
#include "mavis/io/trajectory_file.h"

namespace mavis::apps {

struct TrajectoryInput {
  std::filesystem::path path{};
  io::TrajectoryFormat format = io::TrajectoryFormat::kAuto;
  std::filesystem::path kitti_times{};  // KITTI poses only
};

// Reads a trajectory for evaluation. A TUM file that repeats a stamp (evo's fr2_desk ground truth
// and V102.txt do) is read keeping the first pose of each stamp, with a warning; evo keeps both.
Trajectory ReadTrajectoryForEval(const TrajectoryInput& input);

struct EvalReport {
  std::string reference_name = "reference";  // labels in the table, the JSON and the figure
  std::string estimate_name = "estimate";
  std::filesystem::path out_dir{};  // empty: print only
  bool figure = true;
};

// Computes, prints and (with out_dir) writes the result. A status other than kOk (no matching
// stamps, degenerate alignment, no RPE pairs) is the user's input problem: throws UserError.
eval::AteResult RunAte(const Trajectory& reference, const Trajectory& estimate,
                       const eval::AteOptions& options, const EvalReport& report);
eval::RpeResult RunRpe(const Trajectory& reference, const Trajectory& estimate,
                       const eval::RpeOptions& options, const EvalReport& report);

}  // namespace mavis::apps
