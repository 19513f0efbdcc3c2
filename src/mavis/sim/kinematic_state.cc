#include "mavis/sim/kinematic_state.h"

namespace mavis::sim {

Eigen::Vector3d SpecificForceBody(const KinematicState& state, double gravity) {
  const Eigen::Vector3d a_minus_g = state.a_world + Eigen::Vector3d(0.0, 0.0, gravity);
  return state.T_world_body.rotation().inverse() * a_minus_g;
}

KinematicState AttachedFrame(const KinematicState& body, const SE3d& T_body_frame) {
  const SO3d& R = body.T_world_body.rotation();
  const Eigen::Vector3d& r = T_body_frame.translation();
  const Eigen::Vector3d& w = body.omega_body;
  const SO3d R_frame_body = T_body_frame.rotation().inverse();
  KinematicState out;
  out.t_ns = body.t_ns;
  out.T_world_body = body.T_world_body * T_body_frame;
  out.v_world = body.v_world + R * w.cross(r);
  out.a_world = body.a_world + R * (body.alpha_body.cross(r) + w.cross(w.cross(r)));
  out.omega_body = R_frame_body * w;
  out.alpha_body = R_frame_body * body.alpha_body;
  return out;
}

}  // namespace mavis::sim
