#pragma once

// A multirotor reference in its flat outputs (Mellinger & Kumar, ICRA 2011): position and yaw as
// smooth functions of time, with the derivatives differential flatness needs. flatness.h turns a
// sample into the full body state (attitude from the thrust direction a + g, body rates from the
// jerk); the quadrotor's trajectory mode flies it with its own controller.

#include <Eigen/Core>

namespace mavis::sim {

// One sample of a reference, world frame (z up), SI units.
struct FlatOutput {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d jerk_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d snap_world = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double yaw_acc_rad_s2 = 0.0;
};

// A reference as a function of the time since its start. Outside [0, duration_s()] it holds its
// end points (at rest for the generators that start and end at rest).
class ReferenceTrajectory {
 public:
  virtual ~ReferenceTrajectory() = default;
  virtual FlatOutput Evaluate(double t_s) const = 0;
  virtual double duration_s() const = 0;
};

}  // namespace mavis::sim
