// FlyPlan (pipelines/plan_flight.h): a simulated Bebop 2 flying capture plans on its onboard
// estimate. Scenario-free: the flight builds its own World (no scene, no rendering).

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/pipelines/plan_flight.h"

namespace mavis::pipelines {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = std::numbers::pi;

// A camera at p looking horizontally along yaw and pitch_rad down.
SE3d View(const Eigen::Vector3d& p, double yaw_rad, double pitch_rad) {
  return CameraPose(p, {.body_yaw_rad = yaw_rad, .gimbal_pitch_rad = pitch_rad});
}

struct SquarePlan {
  Eigen::Vector3d start;
  std::vector<Eigen::Vector3d> waypoints;
  std::vector<SE3d> captures;
};

// A 6 m square at 5 m height flown counter-clockwise from its south-west corner, a capture at
// every corner looking at the square's centre 30 deg down; the path back to the start at the
// end. The path starts at the start (as NbvPlan::path_world does).
SquarePlan Square() {
  SquarePlan plan;
  plan.start = Eigen::Vector3d(0.0, 0.0, 5.0);
  const std::vector<Eigen::Vector3d> corners = {
      {6.0, 0.0, 5.0}, {6.0, 6.0, 5.0}, {0.0, 6.0, 5.0}, {0.0, 0.0, 5.0}};
  const Eigen::Vector3d center(3.0, 3.0, 5.0);
  plan.waypoints.push_back(plan.start);
  for (const Eigen::Vector3d& c : corners) {
    plan.waypoints.push_back(c);
    const Eigen::Vector3d d = center - c;
    plan.captures.push_back(View(c, std::atan2(d.y(), d.x()), 30.0 * kPi / 180.0));
  }
  return plan;
}

TEST(CaptureAngles, RecomposeEveryPose) {
  Rng rng(/*seed=*/5);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p = rng.Gaussian3(3.0);
    const Eigen::Vector3d axis = rng.Gaussian3(1.0).normalized();
    const SE3d T(SO3d::Exp(axis * rng.Uniform(-kPi, kPi)), p);
    const SE3d back = CameraPose(p, CaptureAnglesOf(T));
    EXPECT_LT((back.rotation().inverse() * T.rotation()).Log().norm(), 1e-9) << i;
  }
  // Straight down: the yaw carries the rotation about the vertical.
  for (double yaw : {-2.0, 0.0, 0.7, 3.0}) {
    const SE3d down = View(Eigen::Vector3d(1, 2, 3), yaw, kPi / 2.0);
    const CaptureAngles a = CaptureAnglesOf(down);
    EXPECT_NEAR(a.gimbal_pitch_rad, kPi / 2.0, 1e-9);
    EXPECT_NEAR(std::remainder(a.body_yaw_rad - yaw, 2.0 * kPi), 0.0, 1e-9);
    EXPECT_LT((CameraPose(Eigen::Vector3d(1, 2, 3), a).rotation().inverse() * down.rotation())
                  .Log()
                  .norm(),
              1e-9);
  }
  // Level and forward: the optical axis along body x.
  const SE3d forward = View(Eigen::Vector3d::Zero(), 0.0, 0.0);
  EXPECT_LT((forward.rotation() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(),
            1e-12);
}

TEST(FlyPlan, FliesASquareOfCapturesOnItsEstimate) {
  const SquarePlan plan = Square();
  const PlanFlightOptions options;
  const PlanFlightResult r = FlyPlan(plan.start, plan.waypoints, plan.captures, options);
  ASSERT_EQ(r.status, PlanFlightStatus::kOk) << r.message;
  ASSERT_EQ(r.captures.size(), 4u);
  EXPECT_EQ(r.num_captured, 4);
  for (const PlanCapture& c : r.captures) {
    SCOPED_TRACE(c.index);
    EXPECT_TRUE(c.captured) << c.message;
    // In truth, not only in the estimate the capture was judged on: the estimate's drift adds
    // to the tolerance the capture was judged with. Seed 1: at most 0.08 m (seeds 1-20: the
    // worst capture of a flight 0.03-0.17 m, above the 0.15 m tolerance for 2 of 20 seeds).
    EXPECT_LE(c.position_error_m, options.capture_tolerance_m);
    EXPECT_LE(c.yaw_error_rad, 2.0 * options.capture_yaw_tolerance_rad);
    EXPECT_NEAR((c.T_world_cam_true.translation() - c.T_world_cam_requested.translation()).norm(),
                c.position_error_m, 1e-9);
    // The gimbal holds the requested pitch: only the yaw differs from the request.
    const Eigen::Vector3d axis_true = c.T_world_cam_true.rotation() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d axis_req = c.T_world_cam_requested.rotation() * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(axis_true.z(), axis_req.z(), 1e-9);
  }
  // The flown path: 24 m of square at 1 m/s with a stop at every corner.
  EXPECT_GT(r.length_m, 23.5);
  EXPECT_LT(r.length_m, 27.0);
  EXPECT_GT(r.duration_s, 24.0);
  EXPECT_LT(r.duration_s, 60.0);
  // Seed 1: 0.08 m RMS / 0.14 m max against the reference, 0.12 m max from the polyline, of
  // which the estimate's error is 0.07 m RMS (seeds 1-20: RMS 0.06-0.14 m, max up to 0.23 m).
  EXPECT_LT(r.tracking_rms_m, 0.15);
  EXPECT_LT(r.tracking_max_m, 0.30);
  EXPECT_LT(r.cross_track_max_m, 0.30);
  EXPECT_LT(r.control_rms_m, 0.10);
  // navdata velocity + barometer: the estimate drifts, mostly in height (the barometer's drift).
  // Seed 1: 0.04 m after 39 s; seeds 1-20: 0.02-0.15 m.
  EXPECT_LT(r.final_drift_m, 0.20);
  EXPECT_LT(r.final_yaw_drift_rad, 0.02);
  ASSERT_GE(r.true_path.size(), 2u);
  EXPECT_EQ(r.true_path.size(), r.estimated_path.size());
  EXPECT_NEAR(ToSeconds(r.true_path[1].t_ns - r.true_path[0].t_ns), 0.1, 1e-9);
  std::printf(
      "square: %.1f s, %.2f m, tracking rms %.3f max %.3f, cross-track rms %.3f max %.3f, "
      "control rms %.3f, estimate rms %.3f, drift %.3f m (%.2f, %.2f, %.2f) yaw %.4f rad, "
      "%.0fx real time\n",
      r.duration_s, r.length_m, r.tracking_rms_m, r.tracking_max_m, r.cross_track_rms_m,
      r.cross_track_max_m, r.control_rms_m, r.estimate_error_rms_m, r.final_drift_m,
      r.final_drift_world.x(), r.final_drift_world.y(), r.final_drift_world.z(),
      r.final_yaw_drift_rad, r.realtime_factor);
  for (const PlanCapture& c : r.captures) {
    std::printf("  capture %d: true error %.3f m, yaw %.4f rad, estimate %.3f m, wait %.1f s\n",
                c.index, c.position_error_m, c.yaw_error_rad, c.estimated_position_error_m,
                c.wait_s);
  }
}

TEST(FlyPlan, AContinuedFlightKeepsTheEstimatesOffset) {
  // The vehicle believes it is 0.4 m east and 0.2 m south of where it hovers (an earlier
  // flight's drift): it flies the plan in its belief, so every true capture is off by that much,
  // and the next flight starts from this one's last truth and estimate.
  const SquarePlan plan = Square();
  PlanFlightStart start = PlanFlightStart::At(plan.start);
  const Eigen::Vector3d offset(0.4, -0.2, 0.0);
  start.p_world_true = plan.start - offset;
  const PlanFlightOptions options;
  const PlanFlightResult r = FlyPlan(start, plan.waypoints, plan.captures, options);
  ASSERT_EQ(r.status, PlanFlightStatus::kOk) << r.message;
  ASSERT_FALSE(r.true_path.empty());
  EXPECT_LT((r.true_path.front().T_world_x.translation() - start.p_world_true).norm(), 1e-9);
  // The estimate starts at the believed position; the first measurements move it by their noise.
  EXPECT_LT((r.estimated_path.front().T_world_x.translation() - plan.start).norm(), 0.05);
  for (const PlanCapture& c : r.captures) {
    SCOPED_TRACE(c.index);
    ASSERT_TRUE(c.captured) << c.message;
    // Seed 1 without the offset: at most 0.08 m from the request.
    const Eigen::Vector3d expected = c.T_world_cam_requested.translation() - offset;
    EXPECT_LT((c.T_world_cam_true.translation() - expected).norm(), 0.15);
    EXPECT_GT(c.position_error_m, 0.25);
  }
  EXPECT_GT(r.final_drift_m, 0.3);

  const PlanFlightStart next = PlanFlightStart::ContinueFrom(r);
  EXPECT_EQ(next.p_world_true, r.true_path.back().T_world_x.translation());
  EXPECT_EQ(next.p_world_estimated, r.estimated_path.back().T_world_x.translation());
  ASSERT_TRUE(next.yaw_true_rad && next.yaw_estimated_rad);
  EXPECT_NEAR(*next.yaw_true_rad, *next.yaw_estimated_rad, 0.05);
  EXPECT_NEAR((next.p_world_estimated - next.p_world_true).norm(), r.final_drift_m, 1e-9);
}

TEST(FlyPlan, SameSeedSameFlightOtherSeedOtherNoise) {
  const Eigen::Vector3d start(0.0, 0.0, 3.0);
  const std::vector<Eigen::Vector3d> waypoints = {{3.0, 0.0, 3.0}, {3.0, 0.0, 4.0}};
  const std::vector<SE3d> captures = {View(waypoints[0], 0.5, 0.2)};
  PlanFlightOptions options;
  const PlanFlightResult a = FlyPlan(start, waypoints, captures, options);
  const PlanFlightResult b = FlyPlan(start, waypoints, captures, options);
  options.seed = 2;
  const PlanFlightResult c = FlyPlan(start, waypoints, captures, options);
  ASSERT_EQ(a.status, PlanFlightStatus::kOk) << a.message;
  ASSERT_EQ(a.true_path.size(), b.true_path.size());
  for (std::size_t i = 0; i < a.true_path.size(); ++i) {
    EXPECT_EQ(a.true_path[i].T_world_x.translation(), b.true_path[i].T_world_x.translation());
  }
  EXPECT_EQ(a.captures[0].T_world_cam_true.translation(),
            b.captures[0].T_world_cam_true.translation());
  EXPECT_NE(a.captures[0].T_world_cam_true.translation(),
            c.captures[0].T_world_cam_true.translation());
}

TEST(FlyPlan, ReportsACaptureItCannotSettleOn) {
  const Eigen::Vector3d start(0.0, 0.0, 3.0);
  const std::vector<Eigen::Vector3d> waypoints = {{2.0, 0.0, 3.0}, {2.0, 2.0, 3.0}};
  const std::vector<SE3d> captures = {View(waypoints[0], 0.0, 0.3), View(waypoints[1], 1.0, 0.3)};
  PlanFlightOptions options;
  options.capture_max_speed_mps = 1e-6;  // never this still: the first capture times out
  options.capture_timeout_s = 3.0;
  const PlanFlightResult r = FlyPlan(start, waypoints, captures, options);
  EXPECT_EQ(r.status, PlanFlightStatus::kCaptureMissed);
  EXPECT_EQ(r.num_captured, 0);
  EXPECT_FALSE(r.captures[0].captured);
  EXPECT_THAT(r.captures[0].message, HasSubstr("not settled"));
  EXPECT_THAT(r.message, HasSubstr("0 of 2 captures"));
  EXPECT_NEAR(r.captures[0].wait_s, 3.0, 0.05);
  // The flight went on to the second vertex.
  EXPECT_LT((r.true_path.back().T_world_x.translation() - waypoints[1]).norm(), 0.5);
}

TEST(FlyPlan, RejectsBadInput) {
  const SquarePlan plan = Square();
  const PlanFlightOptions options;
  EXPECT_THAT([&] { FlyPlan(plan.start, {}, plan.captures, options); },
              ThrowsMessage<InvalidOptions>(HasSubstr("no waypoints")));
  std::vector<SE3d> off_path = plan.captures;
  off_path[2] = View(Eigen::Vector3d(3.0, 3.0, 5.0), 0.0, 0.0);
  EXPECT_THAT([&] { FlyPlan(plan.start, plan.waypoints, off_path, options); },
              ThrowsMessage<InvalidOptions>(HasSubstr("capture 2 at (3.000, 3.000, 5.000) is "
                                                      "not a vertex")));
  // Out of order: the second capture lies on a vertex before the first's.
  std::vector<SE3d> backwards = {plan.captures[1], plan.captures[0]};
  EXPECT_THAT([&] { FlyPlan(plan.start, plan.waypoints, backwards, options); },
              ThrowsMessage<InvalidOptions>(HasSubstr("capture 1")));
  std::vector<Eigen::Vector3d> nan_path = plan.waypoints;
  nan_path[3].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { FlyPlan(plan.start, nan_path, plan.captures, options); },
              ThrowsMessage<InvalidOptions>(HasSubstr("waypoint 3")));
  EXPECT_THAT(
      [&] {
        FlyPlan(Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 5), plan.waypoints,
                plan.captures, options);
      },
      ThrowsMessage<InvalidOptions>(HasSubstr("start")));
  std::vector<SE3d> nan_capture = plan.captures;
  nan_capture[1] = SE3d(SO3d(), Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  EXPECT_THAT([&] { FlyPlan(plan.start, plan.waypoints, nan_capture, options); },
              ThrowsMessage<InvalidOptions>(HasSubstr("capture 1 is not finite")));
}

TEST(FlyPlan, RejectsBadOptions) {
  const SquarePlan plan = Square();
  const auto fly = [&](const PlanFlightOptions& o) {
    FlyPlan(plan.start, plan.waypoints, plan.captures, o);
  };
  PlanFlightOptions o;
  o.cruise_speed_mps = 0.0;
  EXPECT_THAT([&] { fly(o); }, ThrowsMessage<InvalidOptions>(HasSubstr("cruise_speed_mps")));
  o = {};
  o.vehicle_preset = "crazyflie";
  EXPECT_THAT([&] { fly(o); }, ThrowsMessage<InvalidOptions>(HasSubstr("bebop2")));
  o = {};
  o.capture_tolerance_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { fly(o); }, ThrowsMessage<InvalidOptions>(HasSubstr("capture_tolerance_m")));
  o = {};
  o.capture_timeout_s = 0.5;  // shorter than settle_s
  EXPECT_THAT([&] { fly(o); }, ThrowsMessage<InvalidOptions>(HasSubstr("capture_timeout_s")));
  o = {};
  o.start_yaw_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { fly(o); }, ThrowsMessage<InvalidOptions>(HasSubstr("start_yaw_rad")));
  o = {};
  o.estimator.navdata_velocity_sigma_mps = -1.0;
  EXPECT_THAT([&] { fly(o); },
              ThrowsMessage<InvalidOptions>(HasSubstr("navdata_velocity_sigma_mps")));
}

}  // namespace
}  // namespace mavis::pipelines
