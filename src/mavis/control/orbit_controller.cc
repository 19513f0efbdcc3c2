#include "mavis/control/orbit_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;
// Below this distance to the target no bearing is defined.
constexpr double kMinTargetDistance = 1e-6;

Eigen::Vector2d Unit(double angle_rad) { return {std::cos(angle_rad), std::sin(angle_rad)}; }

double Heading(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }

// Second-order difference filter shared by the yaw and speed loops: returns (de, d2e) per step and
// advances the history. The first update has no difference, the second no second difference.
struct Differences {
  double de = 0.0;
  double dde = 0.0;
};

template <typename History>
Differences Advance(History& h, double e, bool angular) {
  Differences d;
  if (h.n >= 1) d.de = angular ? WrapAngle(e - h.e) : e - h.e;
  if (h.n >= 2) d.dde = d.de - h.de;
  h.e = e;
  h.de = d.de;
  h.n = std::min(h.n + 1, 2);
  return d;
}

}  // namespace

double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * kPi);  // [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

void OrbitControllerOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(set_range_m, 0.0);
  if (!(set_range_m > 0.0)) {
    MAVIS_CHECK_OPTION_GT(focal_length_px, 0.0);
    MAVIS_CHECK_OPTION_GT(target_height_m, 0.0);
    MAVIS_CHECK_OPTION_GT(desired_image_ratio, 0.0);
    MAVIS_CHECK_OPTION_GT(image_height_px, 0.0);
  }
  MAVIS_CHECK_OPTION_LT(set_range_m, std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_GT(half_fov_deg, 0.0);
  MAVIS_CHECK_OPTION_LT(half_fov_deg, 90.0);
  MAVIS_CHECK_OPTION_GE(yaw_kp, 0.0);
  MAVIS_CHECK_OPTION_GE(yaw_kd, 0.0);
  MAVIS_CHECK_OPTION_GE(yaw_kdd, 0.0);
  MAVIS_CHECK_OPTION_GT(min_speed, 0.0);
  MAVIS_CHECK_OPTION_LE(min_speed, nominal_speed);
  MAVIS_CHECK_OPTION_LE(nominal_speed, max_speed);
  MAVIS_CHECK_OPTION_LT(max_speed, std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_GT(spacing_deg, 0.0);
  MAVIS_CHECK_OPTION_LT(spacing_deg, 180.0);
  MAVIS_CHECK_OPTION_GE(spacing_deadband_m, 0.0);
  MAVIS_CHECK_OPTION_GT(speed_kp, 0.0);
  MAVIS_CHECK_OPTION_GE(speed_kd, 0.0);
  MAVIS_CHECK_OPTION_GE(speed_kdd, 0.0);
  MAVIS_CHECK_OPTION_GE(speed_limit_margin, 0.0);
  MAVIS_CHECK_OPTION_GE(max_target_speed_feedforward, 0.0);
  MAVIS_CHECK_OPTION_GE(target_velocity_filter_s, 0.0);
  MAVIS_CHECK_OPTION_GT(range_gain, 0.0);
  MAVIS_CHECK_OPTION_LT(range_gain, std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_GE(range_integral_gain, 0.0);
  MAVIS_CHECK_OPTION_GE(range_integral_limit_m, 0.0);
  MAVIS_CHECK_OPTION_GT(spacing_full_speed_deg, 0.0);
  MAVIS_CHECK_OPTION_LE(spacing_full_speed_deg, 180.0);
  MAVIS_CHECK_OPTION_GE(spacing_integral_gain, 0.0);
}

double OrbitControllerOptions::DesiredRange() const {
  if (set_range_m > 0.0) return set_range_m;
  return focal_length_px * target_height_m / (desired_image_ratio * image_height_px);
}

SpeedRule PickSpeedRule(double chord_error_m, bool neighbour_behind, double deadband_m) {
  if (std::abs(chord_error_m) <= deadband_m) return SpeedRule::kExact;
  const bool too_close = chord_error_m > 0.0;  // shorter chord than desired
  if (too_close) return neighbour_behind ? SpeedRule::kTooCloseBehind : SpeedRule::kTooCloseInFront;
  return neighbour_behind ? SpeedRule::kTooFarBehind : SpeedRule::kTooFarInFront;
}

OrbitController::OrbitController(const OrbitControllerOptions& options) : options_(options) {
  options_.Check();
  desired_range_m_ = options_.DesiredRange();
}

void OrbitController::Reset() {
  yaw_ = {};
  speed_ = {};
  speed_command_ = 0.0;
  has_speed_command_ = false;
  range_integral_m_s_ = 0.0;
  spacing_integral_s_ = 0.0;
  v_target_filtered_ = Eigen::Vector2d::Zero();
  last_ = {};
}

OrbitCommand OrbitController::Update(const OrbitRobotState& robot,
                                     const Eigen::Vector2d& p_world_target,
                                     std::span<const Eigen::Vector2d> neighbours_p_world,
                                     double dt_s, const Eigen::Vector2d& v_world_target) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    OrbitCommand repeat = last_;
    repeat.status = OrbitStatus::kInvalidDt;
    return repeat;
  }
  bool finite = robot.p_world.allFinite() && std::isfinite(robot.yaw_rad) &&
                std::isfinite(robot.speed_mps) && p_world_target.allFinite() &&
                v_world_target.allFinite();
  for (const Eigen::Vector2d& p : neighbours_p_world) finite = finite && p.allFinite();
  const Eigen::Vector2d to_target = p_world_target - robot.p_world;
  if (!finite || to_target.norm() < kMinTargetDistance) {
    // A stop is the safe answer to a pose or target we cannot use.
    OrbitCommand stop;
    stop.desired_range_m = desired_range_m_;
    stop.status = OrbitStatus::kInvalidInput;
    last_ = stop;
    return stop;
  }

  const OrbitControllerOptions& o = options_;
  const double s = o.direction == OrbitDirection::kCounterClockwise ? 1.0 : -1.0;
  OrbitCommand cmd;
  cmd.desired_range_m = desired_range_m_;
  cmd.range_m = to_target.norm();

  // Range, blend and heading.
  const double bearing = Heading(to_target);
  const double tangent = WrapAngle(bearing - s * kPi / 2.0);
  cmd.tangent_heading_rad = tangent;
  const bool unicycle = o.platform == OrbitPlatform::kUnicycle;
  cmd.camera_range_m =
      unicycle ? std::cos(robot.yaw_rad + s * kPi / 2.0 - bearing) * cmd.range_m : cmd.range_m;
  // Behind the camera (d <= 0) the blend would flip sign; the limit d -> 0+ (turn out, clamped)
  // is the useful answer there.
  constexpr double kMinBlend = -1e6;
  // The range of the blend: along the camera axis (thesis) or the distance. The former moves with
  // the robot's heading, which closes a loop heading -> range -> desired heading that the yaw
  // loop's second difference turns into a step-to-step oscillation once the heading leaves the
  // tangent (as it does to carry a moving target's velocity along).
  const double blend_range = o.blend_on_camera_axis ? cmd.camera_range_m : cmd.range_m;
  cmd.blend = cmd.camera_range_m > 0.0 ? std::max(1.0 - desired_range_m_ / blend_range, kMinBlend)
                                       : kMinBlend;
  // The blend r turns the heading by atan(r / (1 - r)) = atan((d - d*) / d*) off the tangent;
  // the gain and the integral act on that range error e = d - d*. (k = 1 and no integral is the
  // thesis' blend itself.)
  const Eigen::Vector2d blended_thesis =
      cmd.blend * Unit(bearing) + (1.0 - cmd.blend) * Unit(tangent);
  double desired = Heading(blended_thesis);
  const bool shaped = o.range_gain != 1.0 || o.range_integral_gain > 0.0;
  if (shaped && cmd.camera_range_m > 0.0) {
    const double e = blend_range - desired_range_m_;
    const double integral_term = std::clamp(o.range_integral_gain * range_integral_m_s_,
                                            -o.range_integral_limit_m, o.range_integral_limit_m);
    const double offset = std::atan2(o.range_gain * e + integral_term, desired_range_m_);
    desired = WrapAngle(tangent + s * offset);
  }
  const double half_fov = o.half_fov_deg * kDegToRad;
  const double offset = WrapAngle(desired - tangent);
  if (std::abs(offset) > half_fov) {
    desired = WrapAngle(tangent + std::copysign(half_fov, offset));
    cmd.heading_clamped = true;
  }
  if (o.range_integral_gain > 0.0 && !cmd.heading_clamped && cmd.camera_range_m > 0.0) {
    // Integrated on the Euclidean range: the camera-axis range is shorter than the range by the
    // heading's offset from the tangent, a bias the integral must not learn.
    range_integral_m_s_ += (cmd.range_m - desired_range_m_) * dt_s;
    const double bound = o.range_integral_limit_m / o.range_integral_gain;
    range_integral_m_s_ = std::clamp(range_integral_m_s_, -bound, bound);
  }
  cmd.desired_heading_rad = desired;

  // Neighbour spacing and the Table 5.1 speed rule.
  cmd.desired_speed_mps = o.nominal_speed;
  cmd.speed_limit_mps = o.nominal_speed;
  const Eigen::Vector2d* nearest = nullptr;
  for (const Eigen::Vector2d& p : neighbours_p_world) {
    if (nearest == nullptr || (p - robot.p_world).norm() < (*nearest - robot.p_world).norm()) {
      nearest = &p;
    }
  }
  if (nearest != nullptr && (*nearest - p_world_target).norm() > kMinTargetDistance) {
    cmd.has_neighbour = true;
    const Eigen::Vector2d u_me = -to_target.normalized();
    const Eigen::Vector2d u_nn = (*nearest - p_world_target).normalized();
    const double alpha = std::acos(std::clamp(u_me.dot(u_nn), -1.0, 1.0));
    const double alpha_star = o.spacing_deg * kDegToRad;
    const double e_alpha = alpha_star - alpha;
    cmd.spacing_deg = alpha * kRadToDeg;
    cmd.spacing_error_deg = e_alpha * kRadToDeg;
    const double chord_star = 2.0 * desired_range_m_ * std::sin(alpha_star / 2.0);
    const Eigen::Vector2d to_nn = *nearest - robot.p_world;
    cmd.chord_error_m = chord_star - to_nn.norm();
    // Behind/in front of the direction of travel: the heading of a unicycle (as the thesis code),
    // the tangent for a quadrotor, whose yaw points its camera at the target instead.
    const double travel = unicycle ? robot.yaw_rad : tangent;
    cmd.neighbour_behind =
        to_nn.norm() > 0.0 && std::abs(WrapAngle(Heading(to_nn) - travel)) > kPi / 2.0;
    // Phase-angle control: the angle error as an arc at the set range (m), so the dead band
    // keeps its unit.
    const double closeness =
        o.spacing_rule_from_angle ? e_alpha * desired_range_m_ : cmd.chord_error_m;
    cmd.rule = PickSpeedRule(closeness, cmd.neighbour_behind, o.spacing_deadband_m);
    switch (cmd.rule) {
      case SpeedRule::kTooCloseBehind:
      case SpeedRule::kTooFarInFront:
        cmd.speed_limit_mps = o.max_speed;
        break;
      case SpeedRule::kTooCloseInFront:
      case SpeedRule::kTooFarBehind:
        cmd.speed_limit_mps = o.min_speed;
        break;
      case SpeedRule::kNoNeighbour:
      case SpeedRule::kExact:
        cmd.speed_limit_mps = o.nominal_speed;
        break;
    }
    double r2 = std::abs(e_alpha) / (o.spacing_full_speed_deg * kDegToRad);
    if (o.clamp_speed_blend) r2 = std::min(r2, 1.0);
    if (o.spacing_integral_gain > 0.0) {
      // Signed: + where the rule speeds up. The integral closes what a steady speed offset
      // between the robots (a target velocity the feed-forward misses) leaves of the gap.
      const double sign = cmd.speed_limit_mps > o.nominal_speed   ? 1.0
                          : cmd.speed_limit_mps < o.nominal_speed ? -1.0
                                                                  : 0.0;
      spacing_integral_s_ =
          std::clamp(spacing_integral_s_ + sign * r2 * dt_s, -1.0 / o.spacing_integral_gain,
                     1.0 / o.spacing_integral_gain);
      const double u =
          std::clamp(sign * r2 + o.spacing_integral_gain * spacing_integral_s_, -1.0, 1.0);
      cmd.desired_speed_mps = u >= 0.0 ? o.nominal_speed + u * (o.max_speed - o.nominal_speed)
                                       : o.nominal_speed + u * (o.nominal_speed - o.min_speed);
    } else {
      cmd.desired_speed_mps = r2 * cmd.speed_limit_mps + (1.0 - r2) * o.nominal_speed;
    }
  }

  // Target-velocity feed-forward: the orbit (heading blend, spacing speed) is flown in the
  // target's frame and the target's velocity is added.
  Eigen::Vector2d v_target =
      o.target_velocity_feedforward ? v_world_target : Eigen::Vector2d::Zero();
  if (unicycle && v_target.norm() > o.max_target_speed_feedforward) {
    v_target *= o.max_target_speed_feedforward / v_target.norm();
  }
  if (o.target_velocity_filter_s > 0.0) {
    v_target_filtered_ +=
        (1.0 - std::exp(-dt_s / o.target_velocity_filter_s)) * (v_target - v_target_filtered_);
    v_target = v_target_filtered_;
  }
  double desired_speed = cmd.desired_speed_mps;
  const double relative_heading = desired;
  if (unicycle && v_target.squaredNorm() > 0.0) {
    // The unicycle drives the direction of the desired relative velocity plus the target's,
    // clamped around the tangent like the desired heading so that the target stays in view, and
    // its speed loop tracks that sum's length along it. Both come from the desired speed, not
    // from the speed loop's output: a heading that depends on the loop's state couples the yaw
    // and speed loops into a step-to-step oscillation.
    const Eigen::Vector2d v_world = cmd.desired_speed_mps * Unit(desired) + v_target;
    double heading = Heading(v_world);
    const double off = WrapAngle(heading - tangent);
    if (std::abs(off) > half_fov) {
      heading = WrapAngle(tangent + std::copysign(half_fov, off));
      cmd.heading_clamped = true;
    }
    desired = heading;
    cmd.desired_heading_rad = desired;
    desired_speed = std::max(v_world.dot(Unit(heading)), 0.0);
  }

  // Speed loop: a unicycle on its own speed (as the thesis code); a quadrotor on its speed
  // relative to the target, the target's velocity added to its command.
  double v_relative = robot.speed_mps;
  if (!unicycle && last_.v_world.squaredNorm() > 0.0) {
    // The direction of travel is the last commanded velocity, which the velocity loop tracks.
    v_relative = (robot.speed_mps * last_.v_world.normalized() - v_target).norm();
  }
  const double e_v = desired_speed - v_relative;
  const Differences dv = Advance(speed_, e_v, /*angular=*/false);
  // A unicycle's limit includes the target's speed it carries along.
  const double v_limit = o.nominal_speed + o.speed_limit_margin +
                         (unicycle ? std::max(desired_speed - cmd.desired_speed_mps, 0.0) : 0.0);
  const double v_orbit = std::clamp(
      v_relative + o.speed_kp * e_v + o.speed_kd * dv.de + o.speed_kdd * dv.dde, -v_limit, v_limit);
  cmd.v_mps = v_orbit;
  if (!unicycle) {
    cmd.v_world = v_orbit * Unit(desired) + v_target;
    cmd.v_mps = cmd.v_world.norm();
  }

  // Yaw loop: differences per step turned into rates so the gains do not depend on dt. The
  // unicycle steers its heading onto the desired heading; the quadrotor flies the desired
  // heading directly and yaws its camera onto the target.
  const double yaw_error = WrapAngle((unicycle ? desired : bearing) - robot.yaw_rad);
  const Differences d = Advance(yaw_, yaw_error, /*angular=*/true);
  double feedforward = o.orbit_rate_feedforward ? s * v_orbit / cmd.range_m : 0.0;
  if (o.orbit_rate_feedforward && unicycle && v_target.squaredNorm() > 0.0) {
    // The driven direction is that of V = v_rel u(relative heading) + v_target; on the orbit the
    // relative heading turns at s v_rel / range, so V turns at (V x dV/dt) / |V|^2: faster where
    // the target's velocity opposes the orbit, slower where it adds to it.
    const double v_rel = cmd.desired_speed_mps;
    const Eigen::Vector2d v_world = v_rel * Unit(relative_heading) + v_target;
    const Eigen::Vector2d dv_world =
        v_rel * (s * v_rel / cmd.range_m) * Unit(relative_heading + s * kPi / 2.0);
    if (v_world.squaredNorm() > 1e-6) {
      feedforward =
          (v_world.x() * dv_world.y() - v_world.y() * dv_world.x()) / v_world.squaredNorm();
    }
  }
  double w = o.yaw_kp * yaw_error + o.yaw_kd * d.de / dt_s + o.yaw_kdd * d.dde / (dt_s * dt_s) +
             feedforward;
  if (o.max_yaw_rate > 0.0) w = std::clamp(w, -o.max_yaw_rate, o.max_yaw_rate);
  if (unicycle) {
    cmd.omega_radps = w;
  } else {
    cmd.yaw_rate_radps = w;
  }

  last_ = cmd;
  return cmd;
}

}  // namespace mavis::control
