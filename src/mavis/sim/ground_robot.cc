#include "mavis/sim/ground_robot.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::sim {

void GroundRobotParams::Check() const {
  MAVIS_CHECK_OPTION_GT(wheel_base_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_wheel_speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(max_linear_speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(max_angular_speed_rad_s, 0.0);
  MAVIS_CHECK_OPTION_GT(max_linear_accel_mps2, 0.0);
  MAVIS_CHECK_OPTION_GT(max_angular_accel_rad_s2, 0.0);
  MAVIS_CHECK_OPTION_GE(command_latency_s, 0.0);
}

GroundRobotParams IRobotCreate() {
  GroundRobotParams p;
  p.name = "irobot_create";
  p.wheel_base_m = 0.258;
  p.max_wheel_speed_mps = 0.5;
  p.max_linear_speed_mps = 0.5;
  p.max_angular_speed_rad_s = 2.0 * 0.5 / 0.258;
  p.max_linear_accel_mps2 = 1.0;
  p.max_angular_accel_rad_s2 = 6.0;
  return p;
}

void GroundRobotOptions::Check() const { MAVIS_CHECK_OPTION_GT(step_ns, 0); }

GroundRobot::GroundRobot(const GroundRobotParams& params, const GroundRobotOptions& options)
    : params_(params), options_(options), commands_(FromSeconds(params.command_latency_s)) {
  params_.Check();
  options_.Check();
  grid_.x = options_.x_m;
  grid_.y = options_.y_m;
  grid_.yaw = options_.yaw_rad;
  current_ = grid_;
  grid_ns_ = now_ns_ = options_.start_ns;
}

void GroundRobot::SendCommand(Timestamp sent_ns, const UnicycleCommand& command) {
  MAVIS_CHECK(sent_ns >= now_ns_, "command sent at {} ns, in the past of {} ns", sent_ns, now_ns_);
  commands_.Push(sent_ns, command);
}

GroundRobot::State GroundRobot::Step(const State& s, double h) const {
  State next = s;
  const double dv = std::clamp(command_.v_mps - s.v, -params_.max_linear_accel_mps2 * h,
                               params_.max_linear_accel_mps2 * h);
  const double dw =
      std::clamp(command_.omega_rad_s - s.omega, -params_.max_angular_accel_rad_s2 * h,
                 params_.max_angular_accel_rad_s2 * h);
  next.v = s.v + dv;
  next.omega = s.omega + dw;
  next.dv = dv / h;
  next.domega = dw / h;
  const double v = 0.5 * (s.v + next.v);
  const double w = 0.5 * (s.omega + next.omega);
  const double dyaw = w * h;
  // Exact arc of constant (v, w); the chord form avoids dividing by a vanishing w.
  const double chord = std::abs(dyaw) > 1e-9 ? 2.0 * v / w * std::sin(0.5 * dyaw) : v * h;
  const double heading = s.yaw + 0.5 * dyaw;
  next.x = s.x + chord * std::cos(heading);
  next.y = s.y + chord * std::sin(heading);
  next.yaw = std::remainder(s.yaw + dyaw, 2.0 * std::numbers::pi);
  return next;
}

void GroundRobot::AdvanceTo(Timestamp t_ns) {
  MAVIS_CHECK(t_ns >= now_ns_, "cannot go back from {} ns to {} ns", now_ns_, t_ns);
  const double h = ToSeconds(options_.step_ns);
  auto update_command = [&] {
    if (auto c = commands_.PopLatest(grid_ns_)) {
      UnicycleCommand clamped;
      clamped.v_mps =
          std::clamp(c->v_mps, -params_.max_linear_speed_mps, params_.max_linear_speed_mps);
      clamped.omega_rad_s = std::clamp(c->omega_rad_s, -params_.max_angular_speed_rad_s,
                                       params_.max_angular_speed_rad_s);
      const double wheel =
          std::abs(clamped.v_mps) + 0.5 * params_.wheel_base_m * std::abs(clamped.omega_rad_s);
      if (wheel > params_.max_wheel_speed_mps) {
        const double scale = params_.max_wheel_speed_mps / wheel;
        clamped.v_mps *= scale;
        clamped.omega_rad_s *= scale;
      }
      command_ = clamped;
    }
  };
  while (grid_ns_ + options_.step_ns <= t_ns) {
    update_command();
    grid_ = Step(grid_, h);
    grid_ns_ += options_.step_ns;
  }
  if (t_ns > grid_ns_) {
    update_command();
    current_ = Step(grid_, ToSeconds(t_ns - grid_ns_));
  } else {
    current_ = grid_;
  }
  now_ns_ = t_ns;
}

SE3d GroundRobot::T_world_body() const {
  return SE3d(SO3d::RotZ(current_.yaw),
              Eigen::Vector3d(current_.x, current_.y, options_.floor_height_m));
}

KinematicState GroundRobot::kinematics() const {
  KinematicState k;
  k.t_ns = now_ns_;
  k.T_world_body = T_world_body();
  const Eigen::Vector3d forward(std::cos(current_.yaw), std::sin(current_.yaw), 0.0);
  const Eigen::Vector3d left(-forward.y(), forward.x(), 0.0);
  k.v_world = current_.v * forward;
  // Tangential plus centripetal acceleration of the unicycle.
  k.a_world = current_.dv * forward + current_.v * current_.omega * left;
  k.omega_body = Eigen::Vector3d(0.0, 0.0, current_.omega);
  k.alpha_body = Eigen::Vector3d(0.0, 0.0, current_.domega);
  return k;
}

}  // namespace mavis::sim
