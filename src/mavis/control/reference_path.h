#pragma once

// ReferencePath: a smooth reference trajectory (position, velocity, acceleration and yaw at any
// time) for the path follower, in place of the thesis' precomputed B-spline files (thesis-notes
// 2.7): hover, square, circle, diamond, diagonal, or any waypoint list flown at a speed.
//
// Geometry: the polyline through the waypoints with every corner rounded by a circular arc of
// corner_radius_m (smaller where the legs are short), so the path is C1. A corner sharper than
// stop_turn_angle_rad (e.g. the reversal of a back-and-forth diagonal) is not rounded: the
// reference stops there. Circles are exact arcs. Timing: along each stretch between stops a
// trapezoidal speed profile (accelerate at max_accel_mps2 to speed_mps, cruise, decelerate to
// rest), with the cruise speed lowered so the centripetal acceleration on the arcs stays below
// max_accel_mps2. Position and velocity are continuous everywhere; the acceleration is bounded.
// Yaw is held at yaw_rad. World frame, z up, SI units; time in seconds from the path start.

#include <vector>

#include <Eigen/Core>

namespace mavis::control {

struct PathSample {
  double t_s = 0.0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

struct ReferencePathOptions {
  double speed_mps = 0.4;
  double max_accel_mps2 = 0.4;
  double corner_radius_m = 0.3;
  double stop_turn_angle_rad = 2.6;  // ~150 deg
  double yaw_rad = 0.0;
  double start_hold_s = 0.0;  // at rest on the first point before moving
  double end_hold_s = 0.0;    // at rest on the last point after arriving

  void Check() const;
};

class ReferencePath {
 public:
  // Throws InvalidOptions for fewer than one waypoint or a non-finite one (naming its index).
  static ReferencePath FromWaypoints(const std::vector<Eigen::Vector3d>& waypoints,
                                     const ReferencePathOptions& options = {});
  // Circle of `radius_m` around center (horizontal), starting at center + radius (cos, sin)(phase)
  // and flown counter-clockwise seen from above for `laps`.
  static ReferencePath Circle(const Eigen::Vector3d& center_world, double radius_m, double laps,
                              const ReferencePathOptions& options = {}, double phase_rad = 0.0);

  PathSample Sample(double t_s) const;  // clamped to [0, duration]
  // One sample per control tick, t = 0, 1/rate, ..., duration.
  std::vector<PathSample> SampleTicks(double rate_hz) const;
  double duration_s() const { return duration_s_; }
  double length_m() const { return length_m_; }
  const ReferencePathOptions& options() const { return options_; }

 private:
  // A line (arc_angle == 0) from `start` along `direction`, or an arc around `center` from
  // start: p(s) = center + r (-n cos(s / r) + d sin(s / r)) with d the start tangent.
  struct Segment {
    Eigen::Vector3d start = Eigen::Vector3d::Zero();
    Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // from the start towards the centre
    double radius = 0.0;
    double length = 0.0;
    bool arc = false;
  };
  // Segments between two stops, flown with one trapezoidal profile.
  struct Stretch {
    std::vector<Segment> segments;
    double length = 0.0;
    double cruise_speed = 0.0;
    double accel = 0.0;
    double t_start = 0.0;
    double duration = 0.0;
  };

  void AddStretch(Stretch stretch);
  void Finish(const Eigen::Vector3d& last_point);
  static void Evaluate(const Segment& seg, double s, double speed, double accel_along,
                       PathSample& out);

  ReferencePathOptions options_;
  std::vector<Stretch> stretches_;
  Eigen::Vector3d first_point_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_point_ = Eigen::Vector3d::Zero();
  double duration_s_ = 0.0;
  double length_m_ = 0.0;
};

// Hover at p for duration_s.
ReferencePath HoverPath(const Eigen::Vector3d& p_world, double duration_s, double yaw_rad = 0.0);
// Square of side_m centred at center, corners counter-clockwise from (-side/2, -side/2),
// back to the first corner, `laps` times.
ReferencePath SquarePath(const Eigen::Vector3d& center_world, double side_m, int laps = 1,
                         const ReferencePathOptions& options = {});
// The square turned by 45 deg: corners on the axes at half_diagonal_m from the centre.
ReferencePath DiamondPath(const Eigen::Vector3d& center_world, double half_diagonal_m, int laps = 1,
                          const ReferencePathOptions& options = {});
// Back and forth between a and b, `repeats` times (stops at each end).
ReferencePath DiagonalPath(const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world,
                           int repeats = 1, const ReferencePathOptions& options = {});

}  // namespace mavis::control
