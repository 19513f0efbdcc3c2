#include "mavis/control/path_follower.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::control {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double Wrap(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

}  // namespace

void PathFollowerOptions::Check() const {
  roll.Check();
  pitch.Check();
  gaz.Check();
  MAVIS_CHECK_OPTION_GE(yaw_kp, 0.0);
  MAVIS_CHECK_OPTION_GT(yaw_limit, 0.0);
  MAVIS_CHECK_OPTION_LE(yaw_limit, 1.0);
  MAVIS_CHECK_OPTION_GE(velocity_feed_forward_xy, 0.0);
  MAVIS_CHECK_OPTION_GE(velocity_feed_forward_z, 0.0);
  MAVIS_CHECK_OPTION_GE(descent_gain, 1.0);
  MAVIS_CHECK_OPTION_GE(acceleration_feed_forward_s, 0.0);
  MAVIS_CHECK_OPTION_GT(first_dt_s, 0.0);
  MAVIS_CHECK_OPTION_GE(max_dt_s, first_dt_s);
}

PathFollowerOptions ArDrone2PathFollowerOptions() {
  PathFollowerOptions o;
  o.roll = {.kp = -0.247, .ki = -0.01595655, .kd = -0.241, .n = 186.795788820061};
  o.pitch = {.kp = 0.144, .ki = 0.00636200, .kd = 0.267, .n = 203.644790484222};
  o.gaz = {.kp = 0.6, .ki = 0.001, .kd = 0.1, .n = 138.86154504042};
  o.yaw_kp = 6.56418083379724;
  o.yaw_limit = 0.4;
  // c2 = 17.8 m/s, c4 = 35 deg, c8 = 1 m/s (fusion::ArDrone2DroneModel; control does not
  // depend on fusion, so the two numbers are repeated here).
  o.velocity_feed_forward_xy = 1.0 / (17.8 * 35.0 * kDeg);
  o.velocity_feed_forward_z = 1.0 / 1.0;
  o.descent_gain = 2.0;                        // g(u) = 2u for u < 0
  o.acceleration_feed_forward_s = 1.0 / 0.58;  // 1 / c1
  return o;
}

PathFollower::PathFollower(const PathFollowerOptions& options)
    : options_(options), roll_(options.roll), pitch_(options.pitch), gaz_(options.gaz) {
  options_.Check();
}

void PathFollower::Reset() {
  roll_.Reset();
  pitch_.Reset();
  gaz_.Reset();
  has_previous_ = false;
  last_ = {};
}

PathFollowerOutput PathFollower::Update(const VehicleState& state, const PathSample& ref) {
  PathFollowerOutput out;
  out.command = last_;
  const bool finite = state.p_world.allFinite() && state.v_world.allFinite() &&
                      state.R_world_body.quaternion().coeffs().allFinite() &&
                      ref.p_world.allFinite() && ref.v_world.allFinite() &&
                      std::isfinite(ref.yaw_rad);
  if (!finite) {
    out.status = ControlStatus::kInvalidState;
    out.reason = "non-finite state or reference";
    return out;
  }
  if (has_previous_ && state.t_ns <= previous_t_ns_) {
    out.status = ControlStatus::kInvalidTime;
    out.reason = fmt::format("tick at {} s not after the previous one at {} s",
                             FormatSeconds(state.t_ns), FormatSeconds(previous_t_ns_));
    return out;
  }
  const double dt = has_previous_
                        ? std::min(ToSeconds(state.t_ns - previous_t_ns_), options_.max_dt_s)
                        : options_.first_dt_s;
  const Eigen::Matrix3d R = state.R_world_body.matrix();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double c = std::cos(yaw), s = std::sin(yaw);
  const auto to_heading = [&](const Eigen::Vector3d& w) {
    return Eigen::Vector3d(c * w.x() + s * w.y(), -s * w.x() + c * w.y(), w.z());
  };
  const Eigen::Vector3d e = to_heading(ref.p_world - state.p_world);
  const Eigen::Vector3d de = to_heading(ref.v_world - state.v_world);
  const Eigen::Vector3d v_ref =
      to_heading(ref.v_world + options_.acceleration_feed_forward_s * ref.a_world);
  const double k = options_.velocity_feed_forward_xy;
  out.command.pitch = pitch_.Update(e.x(), de.x(), dt, k * v_ref.x()).output;
  out.command.roll = roll_.Update(e.y(), de.y(), dt, -k * v_ref.y()).output;
  out.command.gaz =
      gaz_.Update(e.z(), de.z(), dt, options_.velocity_feed_forward_z * ref.v_world.z()).output;
  if (out.command.gaz < 0.0) out.command.gaz /= options_.descent_gain;
  out.yaw_error_rad = Wrap(ref.yaw_rad - yaw);
  out.command.yaw_rate =
      std::clamp(options_.yaw_kp * out.yaw_error_rad, -options_.yaw_limit, options_.yaw_limit);
  out.error_body = e;
  has_previous_ = true;
  previous_t_ns_ = state.t_ns;
  last_ = out.command;
  return out;
}

}  // namespace mavis::control
