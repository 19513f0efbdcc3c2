#pragma once

// MovingTarget: an object that goes round a closed horizontal path at constant speed (the moving
// target that the robots of thesis ch. 5 orbit). The world moves its mesh to PoseAt(t) each step.
// The target frame has x along the direction of motion and z up; its origin is on the path at
// height height_m (e.g. the floor under a walking person or a toy car).

#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"

namespace mavis::sim {

enum class TargetPath {
  kWaypoints,   // closed polygon through `waypoints` (corners turn the heading instantly)
  kCircle,      // centre, radius_m
  kFigureEight  // Gerono lemniscate x = a sin t, y = (b / 2) sin 2t around the centre
};

struct MovingTargetOptions {
  TargetPath path = TargetPath::kCircle;
  std::vector<Eigen::Vector2d> waypoints = {};  // kWaypoints, world x, y; at least 3
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius_m = 1.0;
  double half_width_m = 2.0;  // a
  double half_depth_m = 1.0;  // b
  bool clockwise = false;     // circle and figure-eight, seen from above
  double speed_mps = 0.3;
  double height_m = 0.0;
  double start_offset_m = 0.0;  // arc length along the path at start_ns
  Timestamp start_ns = 0;       // before it, the target waits at its start point

  void Check() const;
};

class MovingTarget {
 public:
  explicit MovingTarget(const MovingTargetOptions& options);

  SE3d PoseAt(Timestamp t_ns) const;  // T_world_target
  Eigen::Vector3d VelocityAt(Timestamp t_ns) const;
  double path_length_m() const { return cumulative_m_.back(); }

 private:
  // Position and unit tangent at arc length s (wrapped onto the loop).
  void AtArcLength(double s, Eigen::Vector2d& p, Eigen::Vector2d& tangent) const;
  double ArcLengthAt(Timestamp t_ns) const;

  MovingTargetOptions options_;
  // The path as a fine closed polyline with cumulative arc lengths (exact for kWaypoints; for
  // the curves, 4096 samples keep the position error below 1e-5 of the radius).
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> cumulative_m_;
};

}  // namespace mavis::sim
