#include "mavis/eval/rpe.h"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::eval {

DeltaUnit ParseDeltaUnit(std::string_view name) {
  if (name == "frames" || name == "f") return DeltaUnit::kFrames;
  if (name == "m" || name == "meters" || name == "metres") return DeltaUnit::kMeters;
  throw UserError(fmt::format("unknown delta unit '{}': use frames or m", name));
}

const char* DeltaUnitName(DeltaUnit unit) { return unit == DeltaUnit::kFrames ? "frames" : "m"; }

void RpeOptions::Check() const {
  association.Check();
  alignment.Check();
  MAVIS_CHECK_OPTION_GT(delta, 0.0);
  MAVIS_CHECK_OPTION_LT(delta, 1e12);  // also rejects NaN and inf
  if (delta_unit == DeltaUnit::kFrames && delta != std::floor(delta)) {
    throw InvalidOptions(
        fmt::format("invalid option: delta = {}, must be a whole number of frames", delta));
  }
}

std::vector<std::pair<std::size_t, std::size_t>> SelectRpePairs(const Trajectory& poses,
                                                                double delta, DeltaUnit unit) {
  std::vector<std::size_t> ids;
  if (unit == DeltaUnit::kFrames) {
    const auto step = static_cast<std::size_t>(delta);
    MAVIS_CHECK(step >= 1, "frame delta {} must be >= 1", delta);
    for (std::size_t i = 0; i < poses.size(); i += step) ids.push_back(i);
  } else {
    double path_m = 0.0;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      if (i > 0) {
        path_m += (poses[i].T_world_x.translation() - poses[i - 1].T_world_x.translation()).norm();
      }
      if (path_m >= delta) {
        ids.push_back(i);
        path_m = 0.0;
      }
    }
  }
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

RpeResult ComputeRpe(const Trajectory& reference, const Trajectory& estimate,
                     const RpeOptions& options) {
  options.Check();
  RpeResult result;
  result.match = MatchTrajectories(reference, estimate, options.association, options.alignment);
  if (result.match.status != EvalStatus::kOk) return result;

  const Trajectory& ref = result.match.reference;
  const Trajectory& est = result.match.aligned_estimate;
  result.pairs =
      SelectRpePairs(options.pairs_from_reference ? ref : est, options.delta, options.delta_unit);
  if (result.pairs.empty()) {
    result.match.status = EvalStatus::kNoPairs;
    result.match.reason = fmt::format("delta = {} {} gives no pose pairs among {} associated poses",
                                      options.delta, DeltaUnitName(options.delta_unit), ref.size());
    return result;
  }

  constexpr double kDegPerRad = 180.0 / std::numbers::pi;
  for (const auto& [i, j] : result.pairs) {
    const SE3d Q_rel = ref[i].T_world_x.inverse() * ref[j].T_world_x;
    const SE3d P_rel = est[i].T_world_x.inverse() * est[j].T_world_x;
    const SE3d E = Q_rel.inverse() * P_rel;
    result.t_ns.push_back(est[j].t_ns);
    result.translation_errors_m.push_back(E.translation().norm());
    result.rotation_errors_deg.push_back(E.rotation().angle() * kDegPerRad);
  }
  result.translation_m = ComputeErrorStatistics(result.translation_errors_m);
  result.rotation_deg = ComputeErrorStatistics(result.rotation_errors_deg);
  return result;
}

}  // namespace mavis::eval
