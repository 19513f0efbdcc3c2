#pragma once

// Aligning an estimated trajectory to its reference before measuring errors: the estimate lives
// in its own world frame (and, for monocular systems, at its own scale), so APE needs the
// transform S_ref_est that maps it onto the reference. The modes and their evo equivalents:
//
//   kNone         identity                                        (evo: no flag)
//   kSe3          Umeyama, rigid (R, t)                           (evo: --align)
//   kSim3         Umeyama with scale (s, R, t)                    (evo: --align --correct_scale)
//   kScale        Umeyama with scale, only s applied             (evo: --correct_scale)
//   kOrigin       T_ref[0] * T_est[0]^-1: first poses coincide   (evo: --align_origin)
//   kTranslation  t = mean(p_ref - p_est): least-squares shift    (no evo equivalent)
//
// Umeyama fits positions only. With num_poses > 0 the fit uses the first num_poses registered
// pairs (evo --n_to_align); the errors are then measured on all poses.

#include <string>
#include <string_view>

#include "mavis/geometry/sim3.h"
#include "mavis/geometry/trajectory.h"

namespace mavis::eval {

enum class AlignmentMode { kNone, kSe3, kSim3, kScale, kOrigin, kTranslation };

// "none", "se3", "sim3", "scale", "origin", "translation".
const char* AlignmentModeName(AlignmentMode mode);
// The names above; throws UserError naming the accepted ones otherwise.
AlignmentMode ParseAlignmentMode(std::string_view name);

struct AlignmentOptions {
  AlignmentMode mode = AlignmentMode::kSe3;
  int num_poses = -1;  // fit on the first num_poses pairs; -1 = all

  void Check() const;  // throws InvalidOptions: num_poses must be -1 or >= 1
};

struct TrajectoryAlignment {
  bool ok = false;
  Sim3d S_ref_est;         // p_ref = S_ref_est * p_est; identity unless ok
  int num_poses_used = 0;  // pairs the fit used
  std::string reason;      // set when !ok: "Umeyama: collinear points: ..."
};

// `reference` and `estimate` are registered: pose k of one belongs to pose k of the other (as
// AssociateTrajectories + SelectPoses produce). A size mismatch is a bug.
TrajectoryAlignment AlignTrajectory(const Trajectory& reference, const Trajectory& estimate,
                                    const AlignmentOptions& options);

// T_ref_x = S_ref_est.TransformPose(T_est_x) for every pose: rotation R R_i, position s R p_i + t.
Trajectory TransformTrajectory(const Sim3d& S_ref_est, const Trajectory& estimate);

}  // namespace mavis::eval
