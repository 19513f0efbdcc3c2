#include "mavis/control/cascaded_position_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::control {

namespace {

PidOptions WithLimits(PidOptions o, double lo, double hi) {
  o.output_min = lo;
  o.output_max = hi;
  return o;
}

double WrapAngle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

bool Finite(const SO3d& R) { return R.quaternion().coeffs().allFinite(); }

const CascadedPositionControllerOptions& Checked(const CascadedPositionControllerOptions& o) {
  o.Check();
  return o;
}

}  // namespace

void CascadedPositionControllerOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(mass_kg, 0.0);
  MAVIS_CHECK_OPTION_GT(gravity_mps2, 0.0);
  MAVIS_CHECK_OPTION_GE(position_gain_xy, 0.0);
  MAVIS_CHECK_OPTION_GE(position_gain_z, 0.0);
  MAVIS_CHECK_OPTION_GT(max_speed_xy_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(max_climb_rate_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(max_descent_rate_mps, 0.0);
  MAVIS_CHECK_OPTION_GE(velocity_feed_forward, 0.0);
  MAVIS_CHECK_OPTION_LE(velocity_feed_forward, 1.0);
  MAVIS_CHECK_OPTION_GE(acceleration_feed_forward, 0.0);
  MAVIS_CHECK_OPTION_LE(acceleration_feed_forward, 1.0);
  velocity_xy.Check();
  velocity_z.Check();
  MAVIS_CHECK_OPTION_GT(max_tilt_rad, 0.0);
  MAVIS_CHECK_OPTION_LT(max_tilt_rad, 1.2);  // ~70 deg: beyond, thrust would not hold height
  MAVIS_CHECK_OPTION_GT(min_thrust_n, 0.0);
  MAVIS_CHECK_OPTION_GT(max_thrust_n, mass_kg * gravity_mps2);  // must be able to hover
  MAVIS_CHECK_OPTION_LT(min_thrust_n, mass_kg * gravity_mps2);
  MAVIS_CHECK_OPTION_GT(max_yaw_rate_rad_s, 0.0);
  MAVIS_CHECK_OPTION_GE(drag_n_per_mps.minCoeff(), 0.0);
  MAVIS_CHECK_OPTION_GT(first_dt_s, 0.0);
  MAVIS_CHECK_OPTION_GE(max_dt_s, first_dt_s);
}

CascadedPositionController::CascadedPositionController(
    const CascadedPositionControllerOptions& options)
    : options_(Checked(options)),
      // Horizontal acceleration a tilt of max_tilt gives at hover thrust; vertical acceleration
      // the thrust range gives when level.
      vx_(WithLimits(options_.velocity_xy, -options_.gravity_mps2 * std::tan(options_.max_tilt_rad),
                     options_.gravity_mps2 * std::tan(options_.max_tilt_rad))),
      vy_(vx_.options()),
      vz_(WithLimits(options_.velocity_z,
                     options_.min_thrust_n / options_.mass_kg - options_.gravity_mps2,
                     options_.max_thrust_n / options_.mass_kg - options_.gravity_mps2)) {
  Reset();
}

void CascadedPositionController::Reset() {
  vx_.Reset();
  vy_.Reset();
  vz_.Reset();
  has_previous_ = false;
  previous_t_ns_ = 0;
  last_command_ = AttitudeThrustSetpoint{};
  last_command_.thrust_n = HoverThrust();
}

ControlOutput CascadedPositionController::Update(const VehicleState& state,
                                                 const PositionReference& reference) {
  const CascadedPositionControllerOptions& o = options_;
  ControlOutput out;
  out.command = last_command_;
  if (!state.p_world.allFinite() || !state.v_world.allFinite() || !Finite(state.R_world_body) ||
      !reference.p_world.allFinite() || !reference.v_world.allFinite() ||
      !reference.a_world.allFinite() || !std::isfinite(reference.yaw_rad) ||
      !std::isfinite(reference.yaw_rate_rad_s)) {
    out.status = ControlStatus::kInvalidState;
    out.reason = "non-finite state or reference: previous command held";
    return out;
  }
  double dt = o.first_dt_s;
  if (has_previous_) {
    if (state.t_ns <= previous_t_ns_) {
      out.status = ControlStatus::kInvalidTime;
      out.reason = fmt::format("state at {} s is not after the previous update at {} s",
                               FormatSeconds(state.t_ns), FormatSeconds(previous_t_ns_));
      return out;
    }
    dt = std::min(ToSeconds(state.t_ns - previous_t_ns_), o.max_dt_s);
  }
  has_previous_ = true;
  previous_t_ns_ = state.t_ns;

  // Position loop: P with speed limits; the horizontal limit keeps the direction.
  const Eigen::Vector3d gain(o.position_gain_xy, o.position_gain_xy, o.position_gain_z);
  Eigen::Vector3d v_sp = o.velocity_feed_forward * reference.v_world +
                         gain.cwiseProduct(reference.p_world - state.p_world);
  const double speed_xy = v_sp.head<2>().norm();
  if (speed_xy > o.max_speed_xy_mps) {
    v_sp.head<2>() *= o.max_speed_xy_mps / speed_xy;
    out.speed_limited = true;
  }
  if (v_sp.z() > o.max_climb_rate_mps || v_sp.z() < -o.max_descent_rate_mps) {
    v_sp.z() = std::clamp(v_sp.z(), -o.max_descent_rate_mps, o.max_climb_rate_mps);
    out.speed_limited = true;
  }
  out.v_setpoint_world = v_sp;

  // Velocity loops.
  const Eigen::Vector3d a_ff = o.acceleration_feed_forward * reference.a_world;
  const Eigen::Vector3d a_sp(vx_.Update(v_sp.x(), state.v_world.x(), dt, a_ff.x()).output,
                             vy_.Update(v_sp.y(), state.v_world.y(), dt, a_ff.y()).output,
                             vz_.Update(v_sp.z(), state.v_world.z(), dt, a_ff.z()).output);
  out.a_setpoint_world = a_sp;

  // Force with thrust and tilt limits: the vertical part first, the horizontal part shrunk.
  Eigen::Vector3d f = o.mass_kg * (a_sp + Eigen::Vector3d(0.0, 0.0, o.gravity_mps2)) +
                      o.drag_n_per_mps.cwiseProduct(state.v_world);
  if (f.z() < o.min_thrust_n || f.z() > o.max_thrust_n) {
    f.z() = std::clamp(f.z(), o.min_thrust_n, o.max_thrust_n);
    out.thrust_limited = true;
  }
  const double tilt_cap = f.z() * std::tan(o.max_tilt_rad);
  const double thrust_cap =
      std::sqrt(std::max(0.0, o.max_thrust_n * o.max_thrust_n - f.z() * f.z()));
  const double horizontal = f.head<2>().norm();
  if (horizontal > std::min(tilt_cap, thrust_cap)) {
    f.head<2>() *= std::min(tilt_cap, thrust_cap) / horizontal;
    (tilt_cap <= thrust_cap ? out.tilt_limited : out.thrust_limited) = true;
  }
  out.force_world = f;

  // Attitude: body z along f, with the commanded yaw (or the current one when yaw is a rate,
  // which is what the vehicle's attitude loop will hold).
  AttitudeThrustSetpoint& cmd = out.command;
  const Eigen::Matrix3d R = state.R_world_body.matrix();
  const double current_yaw = std::atan2(R(1, 0), R(0, 0));
  cmd.yaw_is_rate = reference.yaw_is_rate;
  if (reference.yaw_is_rate) {
    cmd.yaw_rate_rad_s =
        std::clamp(reference.yaw_rate_rad_s, -o.max_yaw_rate_rad_s, o.max_yaw_rate_rad_s);
    cmd.yaw_rad = current_yaw;
  } else {
    cmd.yaw_rate_rad_s = 0.0;
    cmd.yaw_rad = WrapAngle(reference.yaw_rad);
  }
  const double c = std::cos(cmd.yaw_rad);
  const double s = std::sin(cmd.yaw_rad);
  const Eigen::Vector3d f_heading(c * f.x() + s * f.y(), -s * f.x() + c * f.y(), f.z());
  const double norm = f.norm();
  // R = Rz(yaw) Ry(pitch) Rx(roll) puts body z at (sin p cos r, -sin r, cos p cos r) in heading.
  cmd.roll_rad = std::asin(std::clamp(-f_heading.y() / norm, -1.0, 1.0));
  cmd.pitch_rad = std::atan2(f_heading.x(), f_heading.z());
  const double thrust = o.thrust_along_current_body_z ? f.dot(R.col(2)) : norm;
  cmd.thrust_n = std::clamp(thrust, o.min_thrust_n, o.max_thrust_n);
  last_command_ = cmd;
  return out;
}

}  // namespace mavis::control
