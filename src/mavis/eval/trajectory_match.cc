#include "mavis/eval/trajectory_match.h"

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::eval {

const char* EvalStatusName(EvalStatus status) {
  switch (status) {
    case EvalStatus::kOk:
      return "ok";
    case EvalStatus::kNoMatches:
      return "no_matches";
    case EvalStatus::kAlignmentFailed:
      return "alignment_failed";
    case EvalStatus::kNoPairs:
      return "no_pairs";
  }
  MAVIS_CHECK(false, "unknown status {}", static_cast<int>(status));
  return "";
}

TrajectoryMatch MatchTrajectories(const Trajectory& reference, const Trajectory& estimate,
                                  const AssociationOptions& association,
                                  const AlignmentOptions& alignment) {
  association.Check();
  alignment.Check();
  TrajectoryMatch match;
  match.num_reference_poses = reference.size();
  match.num_estimate_poses = estimate.size();
  match.association = AssociateTrajectories(reference, estimate, association);
  if (match.association.size() == 0) {
    match.status = EvalStatus::kNoMatches;
    match.reason = fmt::format(
        "no matching timestamps between {} reference and {} estimate poses with max_diff {} s "
        "and offset {} s",
        reference.size(), estimate.size(), association.max_diff_s, association.offset_s);
    return match;
  }
  match.reference = SelectPoses(reference, match.association.reference_indices);
  const Trajectory estimate_matched = SelectPoses(estimate, match.association.estimate_indices);
  match.alignment = AlignTrajectory(match.reference, estimate_matched, alignment);
  if (!match.alignment.ok) {
    match.status = EvalStatus::kAlignmentFailed;
    match.reason =
        fmt::format("{} alignment on {} poses failed: {}", AlignmentModeName(alignment.mode),
                    match.alignment.num_poses_used, match.alignment.reason);
    return match;
  }
  match.aligned_estimate = TransformTrajectory(match.alignment.S_ref_est, estimate_matched);
  match.status = EvalStatus::kOk;
  return match;
}

}  // namespace mavis::eval
