#include "mavis/eval/ate.h"

#include <cmath>
#include <numbers>

namespace mavis::eval {

void AteOptions::Check() const {
  association.Check();
  alignment.Check();
}

AteResult ComputeAte(const Trajectory& reference, const Trajectory& estimate,
                     const AteOptions& options) {
  options.Check();
  AteResult result;
  result.match = MatchTrajectories(reference, estimate, options.association, options.alignment);
  if (result.match.status != EvalStatus::kOk) return result;

  const Trajectory& ref = result.match.reference;
  const Trajectory& est = result.match.aligned_estimate;
  const std::size_t n = ref.size();
  result.t_ns.reserve(n);
  result.translation_errors_m.reserve(n);
  result.rotation_errors_deg.reserve(n);
  constexpr double kDegPerRad = 180.0 / std::numbers::pi;
  for (std::size_t k = 0; k < n; ++k) {
    const SE3d& T_ref = ref[k].T_world_x;
    const SE3d& T_est = est[k].T_world_x;
    result.t_ns.push_back(est[k].t_ns);
    result.translation_errors_m.push_back((T_est.translation() - T_ref.translation()).norm());
    result.rotation_errors_deg.push_back((T_est.rotation().inverse() * T_ref.rotation()).angle() *
                                         kDegPerRad);
  }
  result.translation_m = ComputeErrorStatistics(result.translation_errors_m);
  result.rotation_deg = ComputeErrorStatistics(result.rotation_errors_deg);
  return result;
}

}  // namespace mavis::eval
