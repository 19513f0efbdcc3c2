// The target-following loop of thesis ch. 5 (pipelines/follow.h) in the arena: two ground robots
// circle the moving target on the estimates of one CoSlamSystem (scenarios/arena_orbit.yaml,
// shortened), and the bad inputs: a scenario without a target, a camera that stops mid-run.
// Skips when no OpenGL context can be created.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/pipelines/follow.h"
#include "mavis/pipelines/follow_scenario.h"
#include "mavis/pipelines/run_folder.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;

// What the loop on estimates measures on this 30 s run now (range 0.10 m, spacing 3.1 deg, in
// view 100 %, target 0.04 m RMS over the steps with > 10 points, ATE 0.025 / 0.034 m; with the
// bundle adjustment in the background 0.19 m, 5.7 deg, 0.22 m, 0.074 / 0.116 m; docs/coslam.md)
// with a margin, so that a regression fails. Before the target-velocity
// feed-forward of the orbit controller the range was 0.46 m and the spacing 8.2 deg (its lag
// behind the moving target).
constexpr double kFollowE2eRangeRms = 0.2;    // m
constexpr double kFollowE2eSpacingRms = 7.0;  // deg
constexpr double kFollowE2eInView = 0.9;
constexpr double kFollowE2eTargetRmsAll = 0.45;  // m
constexpr double kFollowE2eTargetRms = 0.5;      // m, steps with > 10 dynamic points
constexpr double kFollowE2eAte = 0.25;           // m, per robot

fs::path ScenarioPath() { return fs::path(MAVIS_SOURCE_DIR) / "scenarios" / "arena_orbit.yaml"; }

ScenarioOverrides Duration(double duration_s) {
  ScenarioOverrides o;
  o.duration_s = duration_s;
  return o;
}

// Runs the loop; false when this machine cannot render.
bool Follow(FollowScenario& s, FollowResult* result, FollowMetrics* metrics) {
  try {
    *result = RunFollow(s.scenario, s.follow);
  } catch (const InvalidOptions&) {
    throw;
  } catch (const UserError& e) {
    std::cout << "cannot render: " << e.what() << "\n";
    return false;
  }
  *metrics = ComputeFollowMetrics(*result);
  // The run folder, for a look at a failing run (scripts/plot_follow.py RUN).
  const fs::path run = mavis::testing::TestTempDir() / s.scenario.name;
  PrepareRunFolder(run, /*overwrite=*/true);
  WriteFollowRun(run, *result, *metrics, {});
  std::cout << FormatFollowSummary(*metrics) << "run folder " << run.string() << "\n";
  return true;
}

// The goals of the loop on estimates, after the settle time.
void ExpectOrbitGoals(const FollowMetrics& m) {
  ASSERT_GE(m.init_s, 0.0) << "the map never initialised";
  EXPECT_LE(m.init_s, 0.5);
  EXPECT_GT(m.ticks_after_settle, 100);
  // The robots drove (no holding most of the time) and the target estimate existed.
  EXPECT_LT(m.hold_fraction, 0.1);
  EXPECT_GT(m.target_valid_fraction, 0.9);
  for (std::size_t i = 0; i < m.tracked_fraction.size(); ++i) {
    EXPECT_GT(m.tracked_fraction[i], 0.9) << "robot " << i;
  }
  // Thresholds: see kFollowE2eRangeRms.
  EXPECT_LT(m.range_rms_m, kFollowE2eRangeRms);
  EXPECT_LT(m.spacing_rms_deg, kFollowE2eSpacingRms);
  EXPECT_GT(m.in_view_all_fraction, kFollowE2eInView);
  EXPECT_LT(m.target_rms_all_m, kFollowE2eTargetRmsAll);
  EXPECT_GT(m.target_ticks, 50);
  EXPECT_LT(m.target_rms_m, kFollowE2eTargetRms);
  ASSERT_EQ(m.ate_m.size(), 2u);
  for (std::size_t i = 0; i < m.ate_m.size(); ++i) {
    EXPECT_LT(m.ate_m[i], kFollowE2eAte) << "robot " << i;
  }
}

TEST(FollowE2e, TwoRobotsOrbitTheMovingTargetOnTheirEstimates) {
  FollowScenario s = LoadFollowScenario(ScenarioPath(), Duration(30.0));
  ASSERT_FALSE(s.follow.controller_on_truth);  // the controllers see only estimates
  s.follow.settle_s = 15.0;
  FollowResult r;
  FollowMetrics m;
  if (!Follow(s, &r, &m)) GTEST_SKIP() << "no OpenGL context on this machine";
  ExpectOrbitGoals(m);
}

// The same loop with the bundle adjustment on a worker thread: robot 2 is lost at 3.8 s (15 map
// points in view) and, the map being unable to register it, placed back from robot 1's view at
// the next step (docs/coslam.md). Before that placement it stayed lost and both robots held.
TEST(FollowE2e, TheLoopMeetsItsGoalsWithTheBundleAdjustmentInTheBackground) {
  FollowScenario s = LoadFollowScenario(ScenarioPath(), Duration(30.0));
  s.follow.settle_s = 15.0;
  s.follow.coslam.ba_in_background = true;
  FollowResult r;
  FollowMetrics m;
  if (!Follow(s, &r, &m)) GTEST_SKIP() << "no OpenGL context on this machine";
  ExpectOrbitGoals(m);
  int lost = 0, placed = 0;
  for (const std::string& e : r.events) {
    lost += e.find("camera lost") != std::string::npos ? 1 : 0;
    placed += e.find("placed from") != std::string::npos ? 1 : 0;
  }
  std::cout << lost << " losses, " << placed << " placements\n";
  EXPECT_LE(lost, placed);  // every loss ends in a placement (none is also fine)
}

TEST(FollowE2e, AScenarioWithoutATargetIsReported) {
  FollowScenario s = LoadFollowScenario(ScenarioPath(), Duration(2.0));
  s.scenario.world.targets.clear();
  try {
    RunFollow(s.scenario, s.follow);
    FAIL() << "no error for a scenario without a target";
  } catch (const InvalidOptions& e) {
    EXPECT_NE(std::string(e.what()).find("no moving target"), std::string::npos) << e.what();
  }
}

TEST(FollowE2e, BadFollowSectionNamesTheLine) {
  const std::string text = "flight:\n  estimator: coslam\n  orbit: {set_range_m: -1}\n";
  try {
    ParseFollowSection(text, "bad.yaml");
    FAIL() << "no error for a negative range";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:3"), std::string::npos) << e.what();
  }
}

TEST(FollowE2e, ACameraThatStopsIsReportedAndTheRunGoesOn) {
  FollowScenario s = LoadFollowScenario(ScenarioPath(), Duration(8.0));
  s.follow.camera_stops.push_back({.robot = "robot2", .start_s = 4.0});
  s.follow.settle_s = 0.0;
  FollowResult r;
  FollowMetrics m;
  if (!Follow(s, &r, &m)) GTEST_SKIP() << "no OpenGL context on this machine";
  ASSERT_FALSE(r.samples.empty());
  EXPECT_NEAR(r.simulated_s, 8.0, 0.11);  // the run went to its end
  const bool reported = std::any_of(r.events.begin(), r.events.end(), [](const std::string& e) {
    return e.find("robot2: camera stopped") != std::string::npos;
  });
  EXPECT_TRUE(reported);
  // After the stop: robot2's camera is lost and it stands still once its pose is too old;
  // robot1 keeps tracking.
  const FollowSample& last = r.samples.back();
  ASSERT_EQ(last.robots.size(), 2u);
  EXPECT_EQ(last.robots[1].camera_state, "lost");
  EXPECT_TRUE(last.robots[1].camera_stopped);
  EXPECT_EQ(last.robots[1].hold, "no own pose");
  EXPECT_EQ(last.robots[1].v_cmd, 0.0);
  EXPECT_TRUE(last.robots[0].pose_valid);
  for (const FollowSample& sample : r.samples) {
    for (const FollowRobotSample& rs : sample.robots) {
      EXPECT_TRUE(std::isfinite(rs.v_cmd) && std::isfinite(rs.omega_cmd));
    }
  }
}

}  // namespace
}  // namespace mavis::pipelines
