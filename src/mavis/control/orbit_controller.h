#pragma once

// OrbitController: keeps one camera robot circling a moving target at a set range and at a set
// angular spacing from its nearest neighbour (thesis ch.5, the orbittarget controller of the
// CoSLAM target-following system). Everything is planar, in the world x-y plane, SI units.
//
// Per update, for the robot at p with heading psi and the target at p_t:
//  - desired range d* = f * target_height / (image_ratio * image_height), the distance at which the
//    target fills image_ratio of the image height, or a set range;
//  - bearing psi_t = atan2(p_t - p); tangent heading psi_c = psi_t - s pi/2 (s = +1 for a
//    counter-clockwise orbit, target on the left), camera axis at psi + s pi/2 (the camera looks
//    at the orbit centre side), range along the camera axis d = cos(psi + s pi/2 - psi_t) |p_t -
//    p|;
//  - blend r = 1 - d*/d; desired heading = direction of r u(psi_t) + (1 - r) u(psi_c): too far
//    turns in, too close turns out; clamped to psi_c +- half FOV so the target stays in view.
//    That is a heading atan((d - d*) / d*) off the tangent; range_gain k and an integral (both
//    off by default) make it atan((k e + ki int(e dt)) / d*), e = d - d*;
//  - yaw loop omega = kp e + kd de/dt + kdd d2e/dt2 (+ the orbit rate s v / |p_t - p| as feed-
//    forward, which the thesis code lacks and without which the heading lag makes the robot
//    settle ~0.35 m outside the set range at 0.3 m/s);
//  - neighbour spacing: alpha = angle between the target->robot directions of this robot and its
//    nearest neighbour, e_alpha = alpha* - alpha; chord error e_d = 2 d* sin(alpha*/2) - |p_nn -
//    p|; Table 5.1 picks the speed limit (too close: speed up if the neighbour is behind, slow down
//    if it is in front; too far: the reverse); v_des = r2 v_lim + (1 - r2) v_nominal, r2 =
//    |e_alpha| / (pi/4);
//    (phase-angle variant: too close / too far from e_alpha instead of e_d; r2 reaches 1 at
//    spacing_full_speed_deg, thesis 45 deg; optional integral on the signed r2);
//  - target-velocity feed-forward (not in the thesis code): the heading blend and v_des are flown
//    relative to the target and the target's velocity is added: a unicycle drives the direction
//    of v_des u(desired) + v_target (clamped like the heading) at its length along it, with the
//    turn rate of that sum as the yaw feed-forward; without it a unicycle settles about
//    d* |v_target| / v off the set range;
//  - speed loop (per update, as coded): v <- v + kv e_v + kv_d de_v + kv_dd d2e_v, e_v = v_des - v
//    measured, clipped to +-(v_nominal + 0.1) (plus the fed-forward target speed); a quadrotor
//    runs it on its speed relative to the target and adds the target's velocity to its command.
// Outputs: (v, omega) for a unicycle ground robot, and for a quadrotor a world-frame horizontal
// velocity along the desired heading plus the yaw rate that points its forward camera at the
// target (a holonomic vehicle needs no tangent heading lag, so its velocity takes the desired
// heading directly).
//
// Bad input (non-finite values, the robot on the target) or a non-positive dt gives a status and a
// stop command (unicycle) / the last command; never NaN.

#include <span>

#include <Eigen/Core>

namespace mavis::control {

enum class OrbitDirection { kCounterClockwise, kClockwise };

// kUnicycle: heading = direction of travel, the camera looks sideways at the orbit centre.
// kQuadrotor: holonomic, the camera looks forward (body x) and is yawed onto the target.
enum class OrbitPlatform { kUnicycle, kQuadrotor };

struct OrbitControllerOptions {
  // Desired range from the desired image size of the target (defaults: the thesis' Logitech
  // camera and 0.86 m target at 70 % of a 480 px image, d* = 1.648 m).
  double focal_length_px = 643.95;
  double target_height_m = 0.86;
  double desired_image_ratio = 0.7;  // target height / image height
  double image_height_px = 480.0;
  double set_range_m = 0.0;  // > 0 overrides the image-size rule

  OrbitPlatform platform = OrbitPlatform::kUnicycle;
  OrbitDirection direction = OrbitDirection::kCounterClockwise;
  double half_fov_deg = 25.0;  // heading clamp around the tangent heading
  // The blend's range d: along the camera axis as the thesis code (true), or the distance to the
  // target (false; the two agree on the tangent). A target behind the camera turns out either way.
  bool blend_on_camera_axis = false;

  // Yaw loop. The thesis code's (Kp, Kd, "Ki" on the second difference) = (1, 2, 3) act per
  // 0.1 s step; these are the same gains per second.
  double yaw_kp = 1.0;        // 1/s
  double yaw_kd = 0.2;        // s^0 (times de/dt in rad/s)
  double yaw_kdd = 0.03;      // s (times d2e/dt2 in rad/s^2)
  double max_yaw_rate = 4.0;  // rad/s; <= 0 disables the limit (the code has it disabled)
  bool orbit_rate_feedforward = true;
  // Add the target's velocity to the commanded velocity (thesis code: none): the orbit is then
  // flown relative to the target. Without it a quadrotor around a target at 0.1 m/s leaves ~0.6 m
  // RMS range error, with it ~0.02 m; a unicycle settles d* v_target / v outside (or inside) the
  // set range (closed-loop tests). A unicycle drives the direction of the sum, clamped like the
  // heading, at its length.
  bool target_velocity_feedforward = true;
  // The unicycle's feed-forward speed is limited to this (m/s): a target velocity estimate that
  // jumps with its point set must not throw the robot off its orbit.
  double max_target_speed_feedforward = 0.15;
  // Time constant (s) of a first-order low-pass on the fed-forward target velocity, which starts
  // from zero (0 = none). An estimated velocity jitters from step to step, and at a third of the
  // orbit speed its jitter turns a unicycle's heading by tens of degrees.
  double target_velocity_filter_s = 0.0;

  // Range loop. The thesis' blend r = 1 - d*/d turns the heading atan(k (d - d*) / d*) off the
  // tangent with k = range_gain = 1, a radial time constant of d*/v (7.7 s at 2.3 m and 0.3 m/s).
  double range_gain = 1.0;
  // Integral action on the range error (1/s; 0 = none): the heading offset is taken from
  // e + range_integral_gain * integral(e dt), e = d - d*, which removes what the feed-forward
  // leaves (heading lag, a biased target velocity). The integral term is bounded by
  // range_integral_limit_m, and it holds while the heading is clamped (anti-windup).
  double range_integral_gain = 0.0;
  double range_integral_limit_m = 0.5;

  // Spacing (Table 5.1). too close / too far from the angle error e_alpha (phase-angle control,
  // true) or from the chord error e_d as the thesis code (false); they agree when both robots are
  // at the same range, and the angle is what the spacing goal is measured on.
  bool spacing_rule_from_angle = false;
  // r2 = |e_alpha| / spacing_full_speed_deg (thesis: 45 deg): the angle error at which the speed
  // limit of the rule is reached.
  double spacing_full_speed_deg = 45.0;
  // Integral action on the spacing (1/s; 0 = none): r2 of the rule, signed (+ speed up), is
  // integrated and added, bounded by 1.
  double spacing_integral_gain = 0.0;

  // Table 5.1 speeds.
  double nominal_speed = 0.3;  // m/s
  double max_speed = 0.4;
  double min_speed = 0.2;
  double spacing_deg = 30.0;        // desired angle between neighbours seen from the target
  double spacing_deadband_m = 0.0;  // |e_d| <= this: nominal speed ("exact" row)
  bool clamp_speed_blend = true;    // clamp r2 to [0, 1]; the thesis code does not
  double speed_kp = 0.5;            // speed loop, per update
  double speed_kd = 0.25;
  double speed_kdd = 0.25;
  double speed_limit_margin = 0.1;  // |v| <= nominal_speed + this

  void Check() const;  // throws InvalidOptions naming the field
  double DesiredRange() const;
};

struct OrbitRobotState {
  Eigen::Vector2d p_world = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;    // heading of the body x axis in the world
  double speed_mps = 0.0;  // measured forward (unicycle) or horizontal (quadrotor) speed
};

enum class SpeedRule {
  kNoNeighbour,      // nominal speed
  kExact,            // within the dead band: nominal
  kTooCloseBehind,   // speed up
  kTooCloseInFront,  // slow down
  kTooFarBehind,     // slow down
  kTooFarInFront,    // speed up
};

enum class OrbitStatus { kOk, kInvalidDt, kInvalidInput };

struct OrbitCommand {
  // Unicycle ground robot (kUnicycle; zero for kQuadrotor).
  double v_mps = 0.0;  // forward speed; for kQuadrotor the horizontal speed |v_world|
  double omega_radps = 0.0;
  // Quadrotor (kQuadrotor; zero for kUnicycle): world-frame horizontal velocity and the body yaw
  // rate that points the forward camera at the target.
  Eigen::Vector2d v_world = Eigen::Vector2d::Zero();
  double yaw_rate_radps = 0.0;

  // Diagnostics.
  double desired_range_m = 0.0;
  double range_m = 0.0;         // Euclidean distance to the target
  double camera_range_m = 0.0;  // along the camera axis (d of the blend)
  double blend = 0.0;           // r = 1 - d*/d
  double tangent_heading_rad = 0.0;
  double desired_heading_rad = 0.0;
  bool heading_clamped = false;
  bool has_neighbour = false;
  bool neighbour_behind = false;
  double spacing_deg = 0.0;        // alpha
  double spacing_error_deg = 0.0;  // alpha* - alpha
  double chord_error_m = 0.0;      // e_d
  SpeedRule rule = SpeedRule::kNoNeighbour;
  double speed_limit_mps = 0.0;    // v_lim picked by the rule
  double desired_speed_mps = 0.0;  // v_des
  OrbitStatus status = OrbitStatus::kOk;
};

// The Table 5.1 rule alone (exposed for tests and logs): which speed limit to drive at.
SpeedRule PickSpeedRule(double chord_error_m, bool neighbour_behind, double deadband_m);

// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

class OrbitController {
 public:
  explicit OrbitController(const OrbitControllerOptions& options = {});

  // One update. neighbours: the other robots' positions; the nearest one sets the spacing.
  // v_world_target: the target's velocity estimate (e.g. from its position-velocity KF), fed
  // forward (target_velocity_feedforward); zero for a still or unknown target.
  OrbitCommand Update(const OrbitRobotState& robot, const Eigen::Vector2d& p_world_target,
                      std::span<const Eigen::Vector2d> neighbours_p_world, double dt_s,
                      const Eigen::Vector2d& v_world_target = Eigen::Vector2d::Zero());

  void Reset();
  const OrbitControllerOptions& options() const { return options_; }
  double desired_range_m() const { return desired_range_m_; }

 private:
  OrbitControllerOptions options_;
  double desired_range_m_ = 0.0;
  struct ErrorHistory {
    double e = 0.0;
    double de = 0.0;
    int n = 0;  // updates seen since reset (differences need 1 and 2)
  };
  ErrorHistory yaw_;  // heading error (unicycle) or camera-to-target yaw error (quadrotor)
  ErrorHistory speed_;
  double range_integral_m_s_ = 0.0;  // integral of (d - d*) dt
  double spacing_integral_s_ = 0.0;  // integral of the signed r2 dt
  Eigen::Vector2d v_target_filtered_ = Eigen::Vector2d::Zero();
  double speed_command_ = 0.0;
  bool has_speed_command_ = false;
  OrbitCommand last_;
};

}  // namespace mavis::control
