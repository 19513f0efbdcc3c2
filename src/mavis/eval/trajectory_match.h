#pragma once

// The first two steps that APE and RPE share: associate the estimate with the reference by
// timestamp, then align it (evo's order: sync, then align, then the metric).

#include <cstddef>
#include <string>

#include "mavis/eval/association.h"
#include "mavis/eval/trajectory_alignment.h"
#include "mavis/geometry/trajectory.h"

namespace mavis::eval {

// What happened in an evaluation; anything but kOk leaves the errors empty and sets `reason`.
enum class EvalStatus {
  kOk,
  kNoMatches,        // no stamps within max_diff (wrong offset, or files of different runs)
  kAlignmentFailed,  // degenerate points for Umeyama (too few, collinear)
  kNoPairs,          // RPE: delta too large for the trajectory
};

const char* EvalStatusName(EvalStatus status);  // "ok", "no_matches", ...

struct TrajectoryMatch {
  EvalStatus status = EvalStatus::kNoMatches;
  std::string reason;
  std::size_t num_reference_poses = 0;  // before association
  std::size_t num_estimate_poses = 0;
  Association association;
  TrajectoryAlignment alignment;
  Trajectory reference;         // associated reference poses
  Trajectory aligned_estimate;  // associated estimate poses mapped by alignment.S_ref_est
};

TrajectoryMatch MatchTrajectories(const Trajectory& reference, const Trajectory& estimate,
                                  const AssociationOptions& association,
                                  const AlignmentOptions& alignment);

}  // namespace mavis::eval
