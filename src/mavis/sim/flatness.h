#pragma once

// Differential flatness of a quadrotor: the body state that flies a flat output exactly when the
// only forces are gravity and a thrust along body z (no drag). The body z axis is the thrust
// direction (a + g e_z) / |a + g e_z|; the body x axis is the heading (cos yaw, sin yaw, 0)
// projected onto the plane normal to it; the body rates follow from the jerk and the yaw rate.
// This is how datasets are generated without running the controller: the IMU then measures the
// specific force |a + g e_z| along body z and the rates omega_body, exactly.

#include "mavis/base/timestamp.h"
#include "mavis/sim/kinematic_state.h"
#include "mavis/sim/reference_trajectory.h"

namespace mavis::sim {

// The state at one sample. alpha_body is left zero (it needs the snap's neighbourhood; use
// StateFromTrajectory). Throws std::logic_error (MAVIS_CHECK) when the thrust a + g e_z nearly
// vanishes (free fall has no attitude) or the body z axis lies in the horizontal plane.
KinematicState StateFromFlatOutput(const FlatOutput& ref, Timestamp t_ns,
                                   double gravity = kStandardGravity);

// The state at t_s of a trajectory, stamped t_ns, with alpha_body from central differences of
// the (exact) body rates at t_s +- 1 ms: error ~1e-7 of the rate's third derivative, far below
// what the lever-arm term of a mounted IMU can show.
KinematicState StateFromTrajectory(const ReferenceTrajectory& trajectory, double t_s,
                                   Timestamp t_ns, double gravity = kStandardGravity);

// The attitude alone (the controller's desired attitude for a thrust vector and a yaw).
SO3d AttitudeFromThrustAndYaw(const Eigen::Vector3d& thrust_direction_world, double yaw_rad);

// The yaw of this construction for any attitude: the heading of the horizontal vector in the
// plane of body x and z, so AttitudeFromThrustAndYaw(R e_z, HeadingOf(R)) == R. It differs from
// the ZYX Euler yaw when the body is tilted; a controller that holds one while building the
// attitude with the other turns slowly.
double HeadingOf(const SO3d& R_world_body);

}  // namespace mavis::sim
