#pragma once

// Relative pose error: evo_rpe with consecutive pairs (all_pairs = false), after timestamp
// association and (optional) alignment (trajectory_match.h).
//
// Pairs (i, j) of registered poses are chosen on the aligned estimate (or on the reference with
// pairs_from_reference), exactly as evo's filters do:
//   frames  ids 0, d, 2d, ... (< n); pairs are consecutive ids        (filter_pairs_by_index)
//   metres  walk the poses from the first, adding |p_k - p_k-1| to a running path; when it
//           reaches delta (>= delta), k becomes an id and the path restarts at 0; pairs are
//           consecutive ids. The first pose is not itself an id, so the first pair starts
//           where the path first reaches delta (filter_pairs_by_path)
// For each pair, with Q the reference and P the estimate,
//   E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)
//   translation error |t(E)| (m), rotation error angle(R(E)) (deg, in [0, 180]).

#include <string_view>
#include <utility>
#include <vector>

#include "mavis/base/timestamp.h"
#include "mavis/eval/error_statistics.h"
#include "mavis/eval/trajectory_match.h"

namespace mavis::eval {

enum class DeltaUnit { kFrames, kMeters };

// "frames" (or "f"), "m" (or "meters", "metres"); throws UserError otherwise.
DeltaUnit ParseDeltaUnit(std::string_view name);
const char* DeltaUnitName(DeltaUnit unit);  // "frames", "m"

struct RpeOptions {
  AssociationOptions association{};
  AlignmentOptions alignment{.mode = AlignmentMode::kNone};  // evo_rpe's default
  double delta = 1.0;  // pose pair spacing; a whole number for kFrames
  DeltaUnit delta_unit = DeltaUnit::kFrames;
  bool pairs_from_reference = false;  // evo --pairs_from_reference

  void Check() const;  // throws InvalidOptions: delta > 0 (and whole for frames)
};

struct RpeResult {
  TrajectoryMatch match;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // indices into match.reference
  std::vector<Timestamp> t_ns;               // estimate stamp at the second pose of each pair
  std::vector<double> translation_errors_m;  // |t(E)|
  std::vector<double> rotation_errors_deg;   // angle(R(E))
  ErrorStatistics translation_m;
  ErrorStatistics rotation_deg;

  bool ok() const { return match.status == EvalStatus::kOk; }
};

// The pair selection alone, on any pose sequence (exposed for tests and plots).
std::vector<std::pair<std::size_t, std::size_t>> SelectRpePairs(const Trajectory& poses,
                                                                double delta, DeltaUnit unit);

RpeResult ComputeRpe(const Trajectory& reference, const Trajectory& estimate,
                     const RpeOptions& options);

}  // namespace mavis::eval
