#include "mavis/sim/moving_target.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::sim {

namespace {
constexpr int kCurveSamples = 4096;
}  // namespace

void MovingTargetOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(speed_mps, 0.0);
  if (path == TargetPath::kWaypoints) {
    const int num_waypoints = static_cast<int>(waypoints.size());
    MAVIS_CHECK_OPTION_GE(num_waypoints, 3);
  } else if (path == TargetPath::kCircle) {
    MAVIS_CHECK_OPTION_GT(radius_m, 0.0);
  } else {
    MAVIS_CHECK_OPTION_GT(half_width_m, 0.0);
    MAVIS_CHECK_OPTION_GT(half_depth_m, 0.0);
  }
}

MovingTarget::MovingTarget(const MovingTargetOptions& options) : options_(options) {
  options_.Check();
  const double dir = options_.clockwise ? -1.0 : 1.0;
  switch (options_.path) {
    case TargetPath::kWaypoints:
      points_ = options_.waypoints;
      break;
    case TargetPath::kCircle:
      for (int i = 0; i < kCurveSamples; ++i) {
        const double t = dir * 2.0 * std::numbers::pi * i / kCurveSamples;
        points_.push_back(options_.center +
                          options_.radius_m * Eigen::Vector2d(std::cos(t), std::sin(t)));
      }
      break;
    case TargetPath::kFigureEight:
      for (int i = 0; i < kCurveSamples; ++i) {
        const double t = dir * 2.0 * std::numbers::pi * i / kCurveSamples;
        points_.push_back(options_.center +
                          Eigen::Vector2d(options_.half_width_m * std::sin(t),
                                          0.5 * options_.half_depth_m * std::sin(2.0 * t)));
      }
      break;
  }
  points_.push_back(points_.front());  // close the loop
  cumulative_m_.push_back(0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const double length = (points_[i] - points_[i - 1]).norm();
    MAVIS_CHECK(length > 0.0, "target path repeats point {}", i);
    cumulative_m_.push_back(cumulative_m_.back() + length);
  }
}

double MovingTarget::ArcLengthAt(Timestamp t_ns) const {
  const double t = std::max(0.0, ToSeconds(t_ns - options_.start_ns));
  return options_.start_offset_m + options_.speed_mps * t;
}

void MovingTarget::AtArcLength(double s, Eigen::Vector2d& p, Eigen::Vector2d& tangent) const {
  const double length = path_length_m();
  s = std::fmod(s, length);
  if (s < 0.0) s += length;
  const auto it = std::upper_bound(cumulative_m_.begin(), cumulative_m_.end(), s);
  const std::size_t i = std::clamp<std::size_t>(
      static_cast<std::size_t>(it - cumulative_m_.begin()), 1, points_.size() - 1);
  const double f = (s - cumulative_m_[i - 1]) / (cumulative_m_[i] - cumulative_m_[i - 1]);
  p = points_[i - 1] + f * (points_[i] - points_[i - 1]);
  tangent = (points_[i] - points_[i - 1]).normalized();
}

SE3d MovingTarget::PoseAt(Timestamp t_ns) const {
  Eigen::Vector2d p, tangent;
  AtArcLength(ArcLengthAt(t_ns), p, tangent);
  return SE3d(SO3d::RotZ(std::atan2(tangent.y(), tangent.x())),
              Eigen::Vector3d(p.x(), p.y(), options_.height_m));
}

Eigen::Vector3d MovingTarget::VelocityAt(Timestamp t_ns) const {
  if (t_ns < options_.start_ns) return Eigen::Vector3d::Zero();
  Eigen::Vector2d p, tangent;
  AtArcLength(ArcLengthAt(t_ns), p, tangent);
  return Eigen::Vector3d(tangent.x(), tangent.y(), 0.0) * options_.speed_mps;
}

}  // namespace mavis::sim
