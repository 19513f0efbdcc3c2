#include "mavis/eval/trajectory_alignment.h"

#include <algorithm>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/umeyama.h"

namespace mavis::eval {

namespace {

constexpr std::pair<AlignmentMode, const char*> kModeNames[] = {
    {AlignmentMode::kNone, "none"},     {AlignmentMode::kSe3, "se3"},
    {AlignmentMode::kSim3, "sim3"},     {AlignmentMode::kScale, "scale"},
    {AlignmentMode::kOrigin, "origin"}, {AlignmentMode::kTranslation, "translation"},
};

Eigen::Matrix3Xd Positions(const Trajectory& trajectory, int count) {
  Eigen::Matrix3Xd positions(3, count);
  for (int i = 0; i < count; ++i) positions.col(i) = trajectory[i].T_world_x.translation();
  return positions;
}

}  // namespace

const char* AlignmentModeName(AlignmentMode mode) {
  for (const auto& [m, name] : kModeNames) {
    if (m == mode) return name;
  }
  MAVIS_CHECK(false, "unknown alignment mode {}", static_cast<int>(mode));
  return "";
}

AlignmentMode ParseAlignmentMode(std::string_view name) {
  for (const auto& [mode, mode_name] : kModeNames) {
    if (name == mode_name) return mode;
  }
  throw UserError(fmt::format(
      "unknown alignment '{}': use none, se3, sim3, scale, origin or translation", name));
}

void AlignmentOptions::Check() const {
  if (num_poses != -1) MAVIS_CHECK_OPTION_GE(num_poses, 1);
}

TrajectoryAlignment AlignTrajectory(const Trajectory& reference, const Trajectory& estimate,
                                    const AlignmentOptions& options) {
  options.Check();
  MAVIS_CHECK(reference.size() == estimate.size(), "unregistered trajectories: {} vs {} poses",
              reference.size(), estimate.size());
  const int size = static_cast<int>(reference.size());
  const int count = options.num_poses == -1 ? size : std::min(options.num_poses, size);

  TrajectoryAlignment alignment;
  alignment.num_poses_used = count;
  if (options.mode == AlignmentMode::kNone) {
    alignment.ok = true;
    alignment.num_poses_used = 0;
    return alignment;
  }
  if (count == 0) {
    alignment.reason = "no poses to align";
    return alignment;
  }

  switch (options.mode) {
    case AlignmentMode::kOrigin: {
      // evo's align_origin: the whole first pose, rotation included.
      const SE3d T_ref_est = reference[0].T_world_x * estimate[0].T_world_x.inverse();
      alignment.S_ref_est = Sim3d(T_ref_est);
      alignment.num_poses_used = 1;
      alignment.ok = true;
      return alignment;
    }
    case AlignmentMode::kTranslation: {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int i = 0; i < count; ++i) {
        sum += reference[i].T_world_x.translation() - estimate[i].T_world_x.translation();
      }
      alignment.S_ref_est = Sim3d(1.0, SO3d(), sum / count);
      alignment.ok = true;
      return alignment;
    }
    case AlignmentMode::kSe3:
    case AlignmentMode::kSim3:
    case AlignmentMode::kScale: {
      const bool with_scale = options.mode != AlignmentMode::kSe3;
      const UmeyamaResult fit =
          AlignUmeyama(Positions(estimate, count), Positions(reference, count), with_scale);
      if (!fit.ok) {
        alignment.reason = "Umeyama: " + fit.reason;
        return alignment;
      }
      alignment.S_ref_est =
          options.mode == AlignmentMode::kScale
              ? Sim3d(fit.S_target_source.scale(), SO3d(), Eigen::Vector3d::Zero())
              : fit.S_target_source;
      alignment.ok = true;
      return alignment;
    }
    case AlignmentMode::kNone:
      break;
  }
  MAVIS_CHECK(false, "unhandled alignment mode {}", AlignmentModeName(options.mode));
  return alignment;
}

Trajectory TransformTrajectory(const Sim3d& S_ref_est, const Trajectory& estimate) {
  Trajectory transformed;
  transformed.reserve(estimate.size());
  for (const StampedPose& pose : estimate) {
    transformed.push_back({pose.t_ns, S_ref_est.TransformPose(pose.T_world_x)});
  }
  return transformed;
}

}  // namespace mavis::eval
