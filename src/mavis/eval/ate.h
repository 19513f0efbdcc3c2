#pragma once

// Absolute trajectory error: evo_ape's APE, translation part (the "ATE" of the TUM benchmark)
// and rotation angle, after timestamp association and alignment (trajectory_match.h).
//
// For each associated pair k, with the estimate aligned, T_ref_k = (R_r, p_r) and
// T_est_k = (R_e, p_e):
//   translation error  e_k = |p_e - p_r|                      (m; evo
//   PoseRelation.translation_part) rotation error     a_k = angle(R_e^-1 R_r) in degrees     (evo
//   PoseRelation.rotation_angle_deg)
// The rotation angle is that of the axis-angle vector, in [0, 180].

#include <vector>

#include "mavis/base/timestamp.h"
#include "mavis/eval/error_statistics.h"
#include "mavis/eval/trajectory_match.h"

namespace mavis::eval {

struct AteOptions {
  AssociationOptions association{};
  AlignmentOptions alignment{};  // default: se3 (evo needs --align for the same number)

  void Check() const;
};

struct AteResult {
  TrajectoryMatch match;        // status, association, alignment, the registered trajectories
  std::vector<Timestamp> t_ns;  // estimate stamp of each pair
  std::vector<double> translation_errors_m;  // e_k
  std::vector<double> rotation_errors_deg;   // a_k
  ErrorStatistics translation_m;
  ErrorStatistics rotation_deg;

  bool ok() const { return match.status == EvalStatus::kOk; }
};

AteResult ComputeAte(const Trajectory& reference, const Trajectory& estimate,
                     const AteOptions& options);

}  // namespace mavis::eval
