#pragma once

// KinematicState: the motion of a rigid body at one instant, as the sensor models need it (IMU,
// sonar, altimeter, navdata, ground truth). Every vehicle (quadrotor, ground robot) and the
// differential-flatness generator produce it, so a sensor never knows which vehicle carries it.

#include <Eigen/Core>

#include "mavis/base/constants.h"
#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"

namespace mavis::sim {

struct KinematicState {
  Timestamp t_ns = 0;
  SE3d T_world_body;
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();     // of the body origin, m/s, in world
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();     // of the body origin, m/s^2, in world
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();  // body rate w.r.t. world, rad/s
  Eigen::Vector3d alpha_body = Eigen::Vector3d::Zero();  // d(omega_body)/dt, rad/s^2
};

// What an accelerometer at the body origin measures: f = R_world_body^T (a_world - g_world),
// with g_world = (0, 0, -gravity). At rest on the floor this is +gravity along body z.
Eigen::Vector3d SpecificForceBody(const KinematicState& state, double gravity = kStandardGravity);

// The motion of a frame F rigidly attached to the body at T_body_frame (a sensor's mount): pose
// T_world_frame, velocity and acceleration of F's origin (v + omega x r, a + alpha x r +
// omega x (omega x r)), and omega, alpha in F's axes.
KinematicState AttachedFrame(const KinematicState& body, const SE3d& T_body_frame);

}  // namespace mavis::sim
