#pragma once

// Least-squares similarity (or rigid) alignment of two registered point sets, after
// S. Umeyama, "Least-squares estimation of transformation parameters between two point
// patterns", IEEE PAMI 13(4), 1991.
//
// Finds S_target_source = (s, R, t) minimising sum_i |target_i - (s R source_i + t)|^2, with
// s fixed to 1 unless with_scale. This is the alignment behind evo's `--align` (SE3) and
// `--align --correct_scale` (Sim3): same equations (means, covariance, SVD, reflection fix,
// s = tr(D S) / var(source)), so the same numbers on the same points.
//
// Degenerate input is an expected outcome, reported in the result rather than thrown: fewer
// than 3 point pairs, all source points equal, or a covariance of rank < 2 (collinear points,
// where the rotation about the line is free).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/sim3.h"

namespace mavis {

struct UmeyamaResult {
  bool ok = false;
  Sim3d S_target_source;  // identity unless ok; scale() == 1 unless with_scale
  // Singular values of the 3x3 cross-covariance, largest first (units: source * target).
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();
  std::string reason;  // set when !ok: "collinear points: covariance rank 1, need 2"
};

// source and target hold one point per column and must have the same number of columns
// (a different count is a bug: MAVIS_CHECK).
UmeyamaResult AlignUmeyama(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                           bool with_scale);

// Convenience for point lists.
UmeyamaResult AlignUmeyama(const std::vector<Eigen::Vector3d>& source,
                           const std::vector<Eigen::Vector3d>& target, bool with_scale);

}  // namespace mavis
