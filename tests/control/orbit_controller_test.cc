// OrbitController: each rule of the thesis ch.5 orbit controller on hand-built geometry, then
// short closed loops of ideal unicycles (and quadrotors) around a moving point target.

#include "mavis/control/orbit_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

Eigen::Vector2d OnCircle(double radius, double angle_rad) {
  return radius * Eigen::Vector2d(std::cos(angle_rad), std::sin(angle_rad));
}

// A robot on the circle of the given radius around the origin at the given angle, heading along
// the counter-clockwise tangent.
OrbitRobotState Tangent(double radius, double angle_rad, double speed = 0.3) {
  OrbitRobotState r;
  r.p_world = OnCircle(radius, angle_rad);
  r.yaw_rad = WrapAngle(angle_rad + kPi / 2.0);
  r.speed_mps = speed;
  return r;
}

const Eigen::Vector2d kOrigin = Eigen::Vector2d::Zero();
constexpr double kDt = 0.1;

TEST(OrbitController, DesiredRangeFromDesiredImageSizeOrSetRange) {
  OrbitControllerOptions o;
  EXPECT_NEAR(OrbitController(o).desired_range_m(), 643.95 * 0.86 / (0.7 * 480.0), 1e-12);
  EXPECT_NEAR(OrbitController(o).desired_range_m(), 1.648, 1e-3);
  o.desired_image_ratio = 0.35;  // half the image size: twice the range
  EXPECT_NEAR(OrbitController(o).desired_range_m(), 2.0 * 1.6483, 1e-3);
  o.set_range_m = 2.5;
  EXPECT_DOUBLE_EQ(OrbitController(o).desired_range_m(), 2.5);
}

TEST(OrbitController, OnTheCircleTheDesiredHeadingIsTheTangent) {
  OrbitController c;
  const double d = c.desired_range_m();
  for (double a : {0.0, 1.0, 2.5, -2.0}) {
    const OrbitCommand cmd = c.Update(Tangent(d, a), kOrigin, {}, kDt);
    EXPECT_NEAR(cmd.camera_range_m, d, 1e-9);
    EXPECT_NEAR(cmd.blend, 0.0, 1e-9);
    EXPECT_NEAR(WrapAngle(cmd.desired_heading_rad - (a + kPi / 2.0)), 0.0, 1e-9);
    EXPECT_FALSE(cmd.heading_clamped);
  }
}

TEST(OrbitController, TooFarTurnsInTooCloseTurnsOutByTheBlend) {
  OrbitController c;
  const double d = c.desired_range_m();
  for (double ratio : {1.1, 1.2, 0.9, 0.95}) {
    c.Reset();
    const OrbitCommand cmd = c.Update(Tangent(ratio * d, 0.3), kOrigin, {}, kDt);
    const double r = 1.0 - 1.0 / ratio;
    EXPECT_NEAR(cmd.blend, r, 1e-9);
    // Counter-clockwise: the target is at +90 deg from the tangent, so turning in is positive.
    const double offset = WrapAngle(cmd.desired_heading_rad - cmd.tangent_heading_rad);
    EXPECT_NEAR(offset, std::atan2(r, 1.0 - r), 1e-9) << ratio;
    EXPECT_EQ(offset > 0.0, ratio > 1.0) << ratio;
  }
}

TEST(OrbitController, ClockwiseOrbitMirrorsTheHeading) {
  OrbitControllerOptions o;
  o.direction = OrbitDirection::kClockwise;
  OrbitController c(o);
  const double d = c.desired_range_m();
  OrbitRobotState robot;
  robot.p_world = OnCircle(1.2 * d, 0.0);
  robot.yaw_rad = -kPi / 2.0;  // clockwise tangent; the camera looks right, at the target
  const OrbitCommand cmd = c.Update(robot, kOrigin, {}, kDt);
  EXPECT_NEAR(cmd.tangent_heading_rad, -kPi / 2.0, 1e-9);
  EXPECT_NEAR(cmd.camera_range_m, 1.2 * d, 1e-9);
  EXPECT_LT(WrapAngle(cmd.desired_heading_rad - cmd.tangent_heading_rad), 0.0);  // turns in
}

TEST(OrbitController, HeadingIsClampedToTheHalfFieldOfView) {
  OrbitController c;
  const double d = c.desired_range_m();
  for (double ratio : {3.0, 0.5, 0.2}) {
    c.Reset();
    const OrbitCommand cmd = c.Update(Tangent(ratio * d, 1.0), kOrigin, {}, kDt);
    EXPECT_TRUE(cmd.heading_clamped) << ratio;
    const double offset = WrapAngle(cmd.desired_heading_rad - cmd.tangent_heading_rad);
    EXPECT_NEAR(std::abs(offset), 25.0 * kDeg, 1e-9) << ratio;
    // Driving the desired heading keeps the target within the half FOV of the sideways camera.
    const double camera_axis = cmd.desired_heading_rad + kPi / 2.0;
    const double target_bearing = std::atan2(-std::sin(1.0), -std::cos(1.0));
    EXPECT_LE(std::abs(WrapAngle(target_bearing - camera_axis)), 25.0 * kDeg + 1e-9);
  }
  // Target behind the camera (robot heading the wrong way): still a clamped, finite heading.
  OrbitRobotState away = Tangent(d, 0.0);
  away.yaw_rad += kPi;
  const OrbitCommand cmd = c.Update(away, kOrigin, {}, kDt);
  EXPECT_LT(cmd.camera_range_m, 0.0);
  EXPECT_TRUE(cmd.heading_clamped);
  EXPECT_TRUE(std::isfinite(cmd.omega_radps));
}

TEST(OrbitController, Table51RulePicksTheSpeedLimit) {
  EXPECT_EQ(PickSpeedRule(0.1, true, 0.0), SpeedRule::kTooCloseBehind);
  EXPECT_EQ(PickSpeedRule(0.1, false, 0.0), SpeedRule::kTooCloseInFront);
  EXPECT_EQ(PickSpeedRule(-0.1, true, 0.0), SpeedRule::kTooFarBehind);
  EXPECT_EQ(PickSpeedRule(-0.1, false, 0.0), SpeedRule::kTooFarInFront);
  EXPECT_EQ(PickSpeedRule(0.05, true, 0.1), SpeedRule::kExact);
  EXPECT_EQ(PickSpeedRule(-0.05, false, 0.1), SpeedRule::kExact);
}

struct SpacingCase {
  double neighbour_angle_deg;  // on the same circle; positive = ahead on a ccw orbit
  SpeedRule rule;
  double expected_limit;  // m/s
};

TEST(OrbitController, NeighbourRulesSpeedUpOrSlowDownTowardsTheSpacing) {
  OrbitControllerOptions o;
  const double d = o.DesiredRange();
  const std::vector<SpacingCase> cases = {
      {10.0, SpeedRule::kTooCloseInFront, o.min_speed},
      {-10.0, SpeedRule::kTooCloseBehind, o.max_speed},
      {60.0, SpeedRule::kTooFarInFront, o.max_speed},
      {-60.0, SpeedRule::kTooFarBehind, o.min_speed},
  };
  for (const SpacingCase& k : cases) {
    OrbitController c(o);
    const std::vector<Eigen::Vector2d> nn = {OnCircle(d, k.neighbour_angle_deg * kDeg)};
    const OrbitCommand cmd = c.Update(Tangent(d, 0.0), kOrigin, nn, kDt);
    ASSERT_TRUE(cmd.has_neighbour);
    EXPECT_EQ(cmd.rule, k.rule) << k.neighbour_angle_deg;
    EXPECT_NEAR(cmd.spacing_deg, std::abs(k.neighbour_angle_deg), 1e-9);
    EXPECT_NEAR(cmd.spacing_error_deg, 30.0 - std::abs(k.neighbour_angle_deg), 1e-9);
    EXPECT_NEAR(
        cmd.chord_error_m,
        2.0 * d * (std::sin(15.0 * kDeg) - std::sin(std::abs(k.neighbour_angle_deg) / 2.0 * kDeg)),
        1e-9);
    EXPECT_DOUBLE_EQ(cmd.speed_limit_mps, k.expected_limit);
    const double r2 = std::min(std::abs(30.0 - std::abs(k.neighbour_angle_deg)) / 45.0, 1.0);
    EXPECT_NEAR(cmd.desired_speed_mps, r2 * k.expected_limit + (1.0 - r2) * o.nominal_speed, 1e-12);
  }
  // At the set spacing the desired speed is the nominal one.
  OrbitController c(o);
  const std::vector<Eigen::Vector2d> nn = {OnCircle(d, 30.0 * kDeg)};
  EXPECT_NEAR(c.Update(Tangent(d, 0.0), kOrigin, nn, kDt).desired_speed_mps, o.nominal_speed, 1e-9);
}

TEST(OrbitController, NearestNeighbourSetsTheSpacing) {
  OrbitController c;
  const double d = c.desired_range_m();
  const std::vector<Eigen::Vector2d> nn = {OnCircle(d, 120.0 * kDeg), OnCircle(d, -20.0 * kDeg),
                                           OnCircle(d, 70.0 * kDeg)};
  const OrbitCommand cmd = c.Update(Tangent(d, 0.0), kOrigin, nn, kDt);
  EXPECT_NEAR(cmd.spacing_deg, 20.0, 1e-9);
  EXPECT_TRUE(cmd.neighbour_behind);
}

TEST(OrbitController, SpeedLoopStepsTowardsTheDesiredSpeedAndIsClipped) {
  OrbitControllerOptions o;
  OrbitController c(o);
  const double d = o.DesiredRange();
  // From rest: first update has no differences, v = 0 + 0.5 * 0.3.
  const OrbitCommand first = c.Update(Tangent(d, 0.0, 0.0), kOrigin, {}, kDt);
  EXPECT_NEAR(first.v_mps, 0.5 * o.nominal_speed, 1e-12);
  // Second update at the commanded speed: e = 0.15, de = -0.15.
  const OrbitCommand second = c.Update(Tangent(d, 0.0, first.v_mps), kOrigin, {}, kDt);
  EXPECT_NEAR(second.v_mps, 0.15 + 0.5 * 0.15 + 0.25 * (-0.15), 1e-12);
  // A robot far over speed is pulled back but never commanded beyond nominal + margin.
  OrbitController fast(o);
  const OrbitCommand clipped = fast.Update(Tangent(d, 0.0, 2.0), kOrigin, {}, kDt);
  EXPECT_DOUBLE_EQ(clipped.v_mps, o.nominal_speed + o.speed_limit_margin);
}

TEST(OrbitController, YawLoopTurnsTowardsTheDesiredHeading) {
  OrbitControllerOptions o;
  o.orbit_rate_feedforward = false;
  o.yaw_kd = 0.0;
  o.yaw_kdd = 0.0;
  OrbitController c(o);
  OrbitRobotState robot = Tangent(o.DesiredRange(), 0.0);
  robot.yaw_rad -= 0.2;  // heading 0.2 rad right of the tangent: turn left
  const OrbitCommand cmd = c.Update(robot, kOrigin, {}, kDt);
  const double e = WrapAngle(cmd.desired_heading_rad - robot.yaw_rad);
  EXPECT_GT(e, 0.0);
  EXPECT_NEAR(cmd.omega_radps, o.yaw_kp * e, 1e-12);
  // The limit holds.
  o.yaw_kp = 100.0;
  o.max_yaw_rate = 1.5;
  OrbitController hard(o);
  EXPECT_DOUBLE_EQ(hard.Update(robot, kOrigin, {}, kDt).omega_radps, 1.5);
}

TEST(OrbitController, QuadrotorFliesTheDesiredHeadingAndYawsOntoTheTarget) {
  OrbitControllerOptions o;
  o.platform = OrbitPlatform::kQuadrotor;
  OrbitController c(o);
  const double d = c.desired_range_m();
  OrbitRobotState quad;
  quad.p_world = OnCircle(1.3 * d, 0.0);
  quad.yaw_rad = kPi - 0.3;  // camera 0.3 rad right of the target: yaw left
  quad.speed_mps = 0.3;
  const OrbitCommand cmd = c.Update(quad, kOrigin, {}, kDt);
  EXPECT_DOUBLE_EQ(cmd.v_mps, cmd.v_world.norm());
  EXPECT_NEAR(std::atan2(cmd.v_world.y(), cmd.v_world.x()), cmd.desired_heading_rad, 1e-9);
  EXPECT_GT(WrapAngle(cmd.desired_heading_rad - kPi / 2.0), 0.0);  // too far: turns in
  EXPECT_GT(cmd.yaw_rate_radps, 0.0);
  EXPECT_DOUBLE_EQ(cmd.omega_radps, 0.0);
  EXPECT_NEAR(cmd.camera_range_m, 1.3 * d, 1e-12);
}

TEST(OrbitController, BadInputStopsOrRepeatsAndNeverReturnsNaN) {
  OrbitController c;
  const double d = c.desired_range_m();
  const OrbitCommand good = c.Update(Tangent(d, 0.0), kOrigin, {}, kDt);
  const OrbitCommand repeat = c.Update(Tangent(d, 0.0), kOrigin, {}, 0.0);
  EXPECT_EQ(repeat.status, OrbitStatus::kInvalidDt);
  EXPECT_DOUBLE_EQ(repeat.v_mps, good.v_mps);
  OrbitRobotState nan = Tangent(d, 0.0);
  nan.yaw_rad = std::numeric_limits<double>::quiet_NaN();
  const OrbitCommand stop = c.Update(nan, kOrigin, {}, kDt);
  EXPECT_EQ(stop.status, OrbitStatus::kInvalidInput);
  EXPECT_EQ(stop.v_mps, 0.0);
  EXPECT_EQ(stop.omega_radps, 0.0);
  const std::vector<Eigen::Vector2d> bad_nn = {{std::numeric_limits<double>::infinity(), 0.0}};
  EXPECT_EQ(c.Update(Tangent(d, 0.0), kOrigin, bad_nn, kDt).status, OrbitStatus::kInvalidInput);
  EXPECT_EQ(c.Update(Tangent(d, 0.0), OnCircle(d, 0.0), {}, kDt).status,
            OrbitStatus::kInvalidInput);  // robot on the target
}

TEST(OrbitController, RangeGainAndIntegralShapeTheHeadingOffset) {
  OrbitControllerOptions o;
  o.range_gain = 2.0;
  OrbitController c(o);
  const double d = c.desired_range_m();
  const OrbitCommand cmd = c.Update(Tangent(1.1 * d, 0.3), kOrigin, {}, kDt);
  EXPECT_NEAR(WrapAngle(cmd.desired_heading_rad - cmd.tangent_heading_rad),
              std::atan2(2.0 * 0.1 * d, d), 1e-9);
  // The integral: a steady range error turns the heading further in on every update, up to the
  // bound, and a reset forgets it.
  o.range_gain = 1.0;
  o.range_integral_gain = 0.5;
  o.range_integral_limit_m = 0.1;
  OrbitController integ(o);
  const OrbitRobotState far = Tangent(1.05 * d, 0.3);
  const double first =
      WrapAngle(integ.Update(far, kOrigin, {}, kDt).desired_heading_rad - (0.3 + kPi / 2.0));
  EXPECT_NEAR(first, std::atan2(0.05 * d, d), 1e-9);  // nothing integrated yet
  double offset = first;
  for (int k = 0; k < 200; ++k) {
    offset = WrapAngle(integ.Update(far, kOrigin, {}, kDt).desired_heading_rad - (0.3 + kPi / 2.0));
  }
  EXPECT_GT(offset, first + 0.01);
  EXPECT_NEAR(offset, std::atan2(0.05 * d + 0.1, d), 1e-9);  // at the bound
  integ.Reset();
  EXPECT_NEAR(
      WrapAngle(integ.Update(far, kOrigin, {}, kDt).desired_heading_rad - (0.3 + kPi / 2.0)), first,
      1e-12);
}

TEST(OrbitController, SpacingRuleFromTheAngleAndItsFullSpeedAngle) {
  OrbitControllerOptions o;
  const double d = o.DesiredRange();
  // The neighbour 20 deg ahead but farther out: the chord is longer than the set one (too far by
  // the thesis rule: speed up), the angle is short of 30 deg (too close: slow down).
  const std::vector<Eigen::Vector2d> nn = {OnCircle(1.8 * d, 20.0 * kDeg)};
  OrbitController chord(o);
  const OrbitCommand by_chord = chord.Update(Tangent(d, 0.0), kOrigin, nn, kDt);
  ASSERT_LT(by_chord.chord_error_m, 0.0);
  EXPECT_EQ(by_chord.rule, SpeedRule::kTooFarInFront);
  o.spacing_rule_from_angle = true;
  o.spacing_full_speed_deg = 10.0;
  OrbitController angle(o);
  const OrbitCommand by_angle = angle.Update(Tangent(d, 0.0), kOrigin, nn, kDt);
  EXPECT_EQ(by_angle.rule, SpeedRule::kTooCloseInFront);
  // 10 deg of error is the full speed limit.
  EXPECT_NEAR(by_angle.desired_speed_mps, o.min_speed, 1e-12);
  const std::vector<Eigen::Vector2d> near_set = {OnCircle(d, 25.0 * kDeg)};
  OrbitController half(o);
  EXPECT_NEAR(half.Update(Tangent(d, 0.0), kOrigin, near_set, kDt).desired_speed_mps,
              0.5 * o.min_speed + 0.5 * o.nominal_speed, 1e-9);
}

TEST(OrbitController, SpacingIntegralKeepsPushingWhileTheGapStays) {
  OrbitControllerOptions o;
  o.spacing_integral_gain = 0.5;
  OrbitController c(o);
  const double d = o.DesiredRange();
  // Neighbour 25 deg behind (too close): speed up, more with every update.
  const std::vector<Eigen::Vector2d> nn = {OnCircle(d, -25.0 * kDeg)};
  const double first = c.Update(Tangent(d, 0.0), kOrigin, nn, kDt).desired_speed_mps;
  EXPECT_GT(first, o.nominal_speed);
  double v = first;
  for (int k = 0; k < 100; ++k) v = c.Update(Tangent(d, 0.0), kOrigin, nn, kDt).desired_speed_mps;
  EXPECT_GT(v, first + 0.01);
  EXPECT_LE(v, o.max_speed + 1e-12);
}

TEST(OrbitController, InvalidOptionsThrow) {
  OrbitControllerOptions o;
  o.min_speed = 0.5;  // above nominal
  EXPECT_THROW(OrbitController{o}, InvalidOptions);
  o = {};
  o.half_fov_deg = 95.0;
  EXPECT_THROW(OrbitController{o}, InvalidOptions);
  o = {};
  o.focal_length_px = 0.0;
  EXPECT_THROW(OrbitController{o}, InvalidOptions);
  o.set_range_m = 1.0;  // the image-size rule is unused then
  EXPECT_NO_THROW(OrbitController{o});
  o = {};
  o.range_gain = 0.0;
  EXPECT_THROW(OrbitController{o}, InvalidOptions);
  o = {};
  o.range_integral_gain = -0.1;
  EXPECT_THROW(OrbitController{o}, InvalidOptions);
  o = {};
  o.spacing_full_speed_deg = 0.0;
  EXPECT_THROW(OrbitController{o}, InvalidOptions);
  o = {};
  o.max_target_speed_feedforward = -1.0;
  EXPECT_THROW(OrbitController{o}, InvalidOptions);
}

// Closed loop: ideal unicycles (or holonomic quadrotors) around a target moving on a slow
// circle. Returns the RMS range error and the RMS spacing error (deg) of the last 40 s.
struct LoopResult {
  double range_rms_m = 0.0;
  double spacing_rms_deg = 0.0;
  double min_in_view_fraction = 1.0;
};

LoopResult RunOrbit(const OrbitControllerOptions& options, int num_robots, double duration_s,
                    double target_speed = 0.05, bool give_target_velocity = true) {
  std::vector<OrbitController> controllers(num_robots, OrbitController(options));
  const double d = options.DesiredRange();
  std::vector<OrbitRobotState> robots(num_robots);
  for (int i = 0; i < num_robots; ++i) {
    // Spread start: different ranges and 70 deg apart, heading roughly tangent.
    robots[i].p_world = OnCircle(d * (1.4 - 0.3 * i), -70.0 * kDeg * i);
    robots[i].yaw_rad = WrapAngle(-70.0 * kDeg * i + kPi / 2.0 + 0.3);
  }
  const auto target_at = [&](double t) {
    // On a 1 m circle: the target keeps moving and turning.
    const double w = target_speed;
    return Eigen::Vector2d(0.5 + std::cos(w * t) - 1.0, std::sin(w * t));
  };
  const int steps = static_cast<int>(duration_s / kDt);
  const int measure_from = steps - static_cast<int>(40.0 / kDt);
  double range_sq = 0.0, spacing_sq = 0.0;
  int n_range = 0, n_spacing = 0;
  std::vector<int> in_view(num_robots, 0);
  for (int k = 0; k < steps; ++k) {
    const double t = k * kDt;
    const Eigen::Vector2d target = target_at(t);
    std::vector<OrbitCommand> cmds(num_robots);
    for (int i = 0; i < num_robots; ++i) {
      std::vector<Eigen::Vector2d> others;
      for (int j = 0; j < num_robots; ++j) {
        if (j != i) others.push_back(robots[j].p_world);
      }
      const Eigen::Vector2d v_target =
          give_target_velocity ? Eigen::Vector2d((target_at(t + 1e-3) - target_at(t - 1e-3)) / 2e-3)
                               : Eigen::Vector2d::Zero();
      cmds[i] = controllers[i].Update(robots[i], target, others, kDt, v_target);
      EXPECT_EQ(cmds[i].status, OrbitStatus::kOk);
    }
    for (int i = 0; i < num_robots; ++i) {
      OrbitRobotState& r = robots[i];
      const OrbitCommand& c = cmds[i];
      if (k >= measure_from) {
        range_sq += std::pow(c.range_m - d, 2);
        ++n_range;
        if (c.has_neighbour) {
          spacing_sq += std::pow(c.spacing_error_deg, 2);
          ++n_spacing;
        }
        const Eigen::Vector2d to_t = target - r.p_world;
        const double cam =
            options.platform == OrbitPlatform::kUnicycle ? r.yaw_rad + kPi / 2.0 : r.yaw_rad;
        if (std::abs(WrapAngle(std::atan2(to_t.y(), to_t.x()) - cam)) <= 25.0 * kDeg) ++in_view[i];
      }
      if (options.platform == OrbitPlatform::kUnicycle) {
        r.p_world += kDt * c.v_mps * Eigen::Vector2d(std::cos(r.yaw_rad), std::sin(r.yaw_rad));
        r.yaw_rad = WrapAngle(r.yaw_rad + kDt * c.omega_radps);
      } else {
        r.p_world += kDt * c.v_world;
        r.yaw_rad = WrapAngle(r.yaw_rad + kDt * c.yaw_rate_radps);
      }
      r.speed_mps = c.v_mps;
    }
  }
  LoopResult result;
  result.range_rms_m = std::sqrt(range_sq / std::max(n_range, 1));
  result.spacing_rms_deg = std::sqrt(spacing_sq / std::max(n_spacing, 1));
  for (int i = 0; i < num_robots; ++i) {
    result.min_in_view_fraction =
        std::min(result.min_in_view_fraction, in_view[i] / (steps - measure_from + 0.0));
  }
  return result;
}

// Unicycles. The thesis controller without target-motion feed-forward has a range loop time
// constant of d*/v = 5.5 s, so its error grows with the target's speed: measured RMS range /
// spacing error (2 robots) 0.07 m / 1.9 deg at 0.02 m/s, 0.11 m / 2.9 deg at 0.03 m/s, 0.17 m /
// 5.5 deg at 0.05 m/s, 0.69 m / 9.5 deg at 0.1 m/s. With the target's velocity fed forward (the
// default) 0.006 m / 0.4 deg at 0.03 m/s and 0.06 m / 1.3 deg at 0.1 m/s.
constexpr double kUnicycleTargetSpeed = 0.03;

// The gains the follow pipeline uses (pipelines/follow.cc): a stiffer range loop with a slow
// integral, and the Table 5.1 rule at full speed from 10 deg of spacing error, on the angle.
OrbitControllerOptions TunedOptions() {
  OrbitControllerOptions o;
  o.range_gain = 2.0;
  o.range_integral_gain = 0.05;
  o.spacing_rule_from_angle = true;
  o.spacing_full_speed_deg = 10.0;
  return o;
}

TEST(OrbitControllerClosedLoop, TwoUnicyclesConvergeAroundAMovingTarget) {
  const LoopResult r = RunOrbit({}, 2, 150.0, kUnicycleTargetSpeed);
  RecordProperty("range_rms_m", std::to_string(r.range_rms_m));
  RecordProperty("spacing_rms_deg", std::to_string(r.spacing_rms_deg));
  EXPECT_LT(r.range_rms_m, 0.2);
  EXPECT_LT(r.spacing_rms_deg, 7.0);
  EXPECT_GE(r.min_in_view_fraction, 0.95);
}

TEST(OrbitControllerClosedLoop, ThreeUnicyclesConvergeAroundAMovingTarget) {
  const LoopResult r = RunOrbit({}, 3, 150.0, kUnicycleTargetSpeed);
  RecordProperty("range_rms_m", std::to_string(r.range_rms_m));
  RecordProperty("spacing_rms_deg", std::to_string(r.spacing_rms_deg));
  EXPECT_LT(r.range_rms_m, 0.2);
  EXPECT_LT(r.spacing_rms_deg, 7.0);
  EXPECT_GE(r.min_in_view_fraction, 0.95);
}

TEST(OrbitControllerClosedLoop, TargetVelocityFeedforwardRemovesTheUnicycleLagAtAFasterTarget) {
  // At 0.1 m/s (a third of the orbit speed) the thesis controller lags by tenths of a metre; with
  // the target's velocity fed forward the orbit is flown relative to the target.
  OrbitControllerOptions thesis;
  thesis.target_velocity_feedforward = false;
  const LoopResult lagging = RunOrbit(thesis, 3, 150.0, 0.1);
  EXPECT_GT(lagging.range_rms_m, 0.3);
  EXPECT_GT(lagging.spacing_rms_deg, 5.0);
  const LoopResult fed = RunOrbit({}, 3, 150.0, 0.1);
  RecordProperty("range_rms_m", std::to_string(fed.range_rms_m));
  EXPECT_LT(fed.range_rms_m, 0.1);
  EXPECT_LT(fed.spacing_rms_deg, 3.0);
  EXPECT_GE(fed.min_in_view_fraction, 0.95);
  const LoopResult tuned = RunOrbit(TunedOptions(), 3, 150.0, 0.1);
  RecordProperty("tuned_range_rms_m", std::to_string(tuned.range_rms_m));
  RecordProperty("tuned_spacing_rms_deg", std::to_string(tuned.spacing_rms_deg));
  EXPECT_LT(tuned.range_rms_m, 0.05);
  EXPECT_LT(tuned.spacing_rms_deg, 1.5);
  EXPECT_GE(tuned.min_in_view_fraction, 0.95);
}

TEST(OrbitControllerClosedLoop, WithoutTheOrbitRateFeedforwardTheRangeLags) {
  // Why the orbit-rate feed-forward is on by default: the thesis gains alone leave a heading lag
  // that settles the robot outside the set range even around a still target.
  OrbitControllerOptions o;
  o.orbit_rate_feedforward = false;
  const LoopResult without = RunOrbit(o, 1, 150.0, 0.0);
  const LoopResult with = RunOrbit({}, 1, 150.0, 0.0);
  EXPECT_GT(without.range_rms_m, 0.2);
  EXPECT_LT(with.range_rms_m, 0.05);
}

// Quadrotors fly the blended heading directly and feed the target's velocity forward, so they
// follow a faster target.
TEST(OrbitControllerClosedLoop, ThreeQuadrotorsConvergeAroundAFasterTarget) {
  OrbitControllerOptions o;
  o.platform = OrbitPlatform::kQuadrotor;
  const LoopResult r = RunOrbit(o, 3, 150.0, 0.1);
  RecordProperty("range_rms_m", std::to_string(r.range_rms_m));
  RecordProperty("spacing_rms_deg", std::to_string(r.spacing_rms_deg));
  EXPECT_LT(r.range_rms_m, 0.05);
  EXPECT_LT(r.spacing_rms_deg, 2.0);
  EXPECT_GE(r.min_in_view_fraction, 0.95);
  // Without the target velocity the range loop alone lags the target.
  const LoopResult blind = RunOrbit(o, 3, 150.0, 0.1, /*give_target_velocity=*/false);
  EXPECT_GT(blind.range_rms_m, 0.3);
}

// One unicycle orbiting a target that moves on a straight line at constant velocity: the mean
// range error after convergence (steady-state bias) and the RMS and worst range error.
struct StraightLoopResult {
  double mean_error_m = 0.0;
  double rms_error_m = 0.0;
  double max_abs_error_m = 0.0;
  double in_view_fraction = 0.0;
};

StraightLoopResult OrbitTargetOnALine(const OrbitControllerOptions& options,
                                      const Eigen::Vector2d& v_target, double duration_s,
                                      double converge_s, bool give_target_velocity = true) {
  OrbitController controller(options);
  const double d = options.DesiredRange();
  OrbitRobotState robot;
  robot.p_world = OnCircle(1.2 * d, -0.5);
  robot.yaw_rad = WrapAngle(-0.5 + kPi / 2.0);
  const int steps = static_cast<int>(duration_s / kDt);
  const int measure_from = static_cast<int>(converge_s / kDt);
  double sum = 0.0, sum_sq = 0.0, worst = 0.0;
  int n = 0, in_view = 0;
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector2d target = k * kDt * v_target;
    const OrbitCommand c = controller.Update(
        robot, target, {}, kDt, give_target_velocity ? v_target : Eigen::Vector2d::Zero());
    EXPECT_EQ(c.status, OrbitStatus::kOk);
    if (k >= measure_from) {
      const double e = (target - robot.p_world).norm() - d;
      sum += e;
      sum_sq += e * e;
      worst = std::max(worst, std::abs(e));
      ++n;
      const Eigen::Vector2d to_t = target - robot.p_world;
      const double camera_axis = robot.yaw_rad + kPi / 2.0;
      if (std::abs(WrapAngle(std::atan2(to_t.y(), to_t.x()) - camera_axis)) <= 25.0 * kDeg) {
        ++in_view;
      }
    }
    robot.p_world +=
        kDt * c.v_mps * Eigen::Vector2d(std::cos(robot.yaw_rad), std::sin(robot.yaw_rad));
    robot.yaw_rad = WrapAngle(robot.yaw_rad + kDt * c.omega_radps);
    robot.speed_mps = c.v_mps;
  }
  StraightLoopResult r;
  r.mean_error_m = sum / std::max(n, 1);
  r.rms_error_m = std::sqrt(sum_sq / std::max(n, 1));
  r.max_abs_error_m = worst;
  r.in_view_fraction = in_view / std::max(n + 0.0, 1.0);
  return r;
}

TEST(OrbitControllerClosedLoop, UnicycleHasNoSteadyRangeBiasAroundATargetAtConstantVelocity) {
  // The target crosses the orbit's frame at 0.05 and 0.1 m/s (a sixth and a third of the orbit
  // speed); after 30 s of convergence the range error stays within 5 cm at every step.
  for (const Eigen::Vector2d& v :
       {Eigen::Vector2d(0.05, 0.0), Eigen::Vector2d(-0.06, 0.08), Eigen::Vector2d(0.0, -0.1)}) {
    const StraightLoopResult r = OrbitTargetOnALine({}, v, 150.0, 30.0);
    RecordProperty("max_abs_range_error_m", std::to_string(r.max_abs_error_m));
    EXPECT_LT(std::abs(r.mean_error_m), 0.02) << v.transpose();
    EXPECT_LT(r.max_abs_error_m, 0.05) << v.transpose();
    EXPECT_GE(r.in_view_fraction, 0.99) << v.transpose();
  }
}

TEST(OrbitControllerClosedLoop, FilteredTargetVelocityStillRemovesTheSteadyBias) {
  // The follow pipeline low-passes the estimated velocity and caps it (pipelines/follow.cc); a
  // constant velocity below the cap passes the filter unchanged once it has settled.
  OrbitControllerOptions o;
  o.target_velocity_filter_s = 2.0;
  o.max_target_speed_feedforward = 0.06;
  const StraightLoopResult r = OrbitTargetOnALine(o, {0.03, -0.04}, 150.0, 30.0);
  EXPECT_LT(std::abs(r.mean_error_m), 0.02);
  EXPECT_LT(r.max_abs_error_m, 0.05);
  // Above the cap only the capped part is fed forward: the rest lags as without feed-forward.
  const StraightLoopResult capped = OrbitTargetOnALine(o, {0.0, -0.1}, 150.0, 30.0);
  EXPECT_GT(capped.max_abs_error_m, 0.05);
}

TEST(OrbitControllerClosedLoop, WithoutTheTargetVelocityTheUnicycleRangeIsBiased) {
  // What the feed-forward removes: the thesis' blend alone (and no target velocity) lags a
  // target at 0.1 m/s by tenths of a metre.
  OrbitControllerOptions thesis;
  thesis.target_velocity_feedforward = false;
  const StraightLoopResult r = OrbitTargetOnALine(thesis, {0.0, -0.1}, 150.0, 30.0);
  EXPECT_GT(r.max_abs_error_m, 0.2);
  const StraightLoopResult blind =
      OrbitTargetOnALine({}, {0.0, -0.1}, 150.0, 30.0, /*give_target_velocity=*/false);
  EXPECT_GT(blind.max_abs_error_m, 0.2);
}

}  // namespace
}  // namespace mavis::control
