#pragma once

// Timestamp association of an estimated trajectory with a reference, as evo does it
// (evo.core.sync.associate_trajectories / matching_time_indices):
//
//  - the trajectory with fewer poses drives (the estimate when both have the same count);
//  - each of its poses takes the pose of the other trajectory whose stamp is closest to its own
//    (the earlier one on a tie) and keeps the pair when |t_est + offset - t_ref| <= max_diff;
//  - pairs come out in the order of the driving trajectory.
//
// Like evo this is "closest within max_diff", not a one-to-one assignment: when max_diff exceeds
// half the spacing of the driving trajectory, two of its poses may take the same partner. With
// the usual max_diff = 10 ms and camera-rate estimates against 100-200 Hz ground truth it is
// one-to-one in practice; `num_shared_partners` counts the exceptions.

#include <cstddef>
#include <vector>

#include "mavis/geometry/trajectory.h"

namespace mavis::eval {

struct AssociationOptions {
  double max_diff_s = 0.01;  // evo --t_max_diff
  double offset_s = 0.0;     // added to the estimate's stamps before matching (evo --t_offset)

  void Check() const;  // throws InvalidOptions: max_diff_s must be finite and >= 0
};

struct Association {
  // Matched indices, reference_indices[k] <-> estimate_indices[k].
  std::vector<std::size_t> reference_indices;
  std::vector<std::size_t> estimate_indices;
  bool reference_drives = false;        // true when the reference had fewer poses
  std::size_t num_shared_partners = 0;  // pairs whose partner was already taken by another pair

  std::size_t size() const { return reference_indices.size(); }
};

// Both trajectories must be sorted by time (Trajectory's contract; a violation is a bug).
Association AssociateTrajectories(const Trajectory& reference, const Trajectory& estimate,
                                  const AssociationOptions& options);

// The poses of `trajectory` at `indices`, in that order.
Trajectory SelectPoses(const Trajectory& trajectory, const std::vector<std::size_t>& indices);

}  // namespace mavis::eval
