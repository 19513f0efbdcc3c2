// WaypointSequencer and the mission generators, alone and in a closed loop with the controller.

#include "mavis/control/waypoint_sequencer.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/control/missions.h"
#include "point_mass_model.h"
#include "test_support.h"

namespace mavis::control {
namespace {

using ::mavis::testing::MatrixNear;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr Timestamp kMs = 1'000'000;

std::vector<Waypoint> TwoWaypoints() {
  Waypoint a, b;
  a.p_world = Eigen::Vector3d(0.0, 0.0, 1.0);
  a.acceptance_radius_m = 0.1;
  a.hold_time_s = 1.0;
  b.p_world = Eigen::Vector3d(1.0, 0.0, 1.0);
  b.yaw_rad = 0.5;
  return {a, b};
}

TEST(WaypointSequencer, AdvancesAfterHoldingInsideTheAcceptanceRadius) {
  WaypointSequencer seq(TwoWaypoints());
  EXPECT_EQ(seq.Update(0, {0.5, 0.0, 1.0}).index, 0);  // outside
  EXPECT_FALSE(seq.state().inside);
  SequencerState s = seq.Update(100 * kMs, {0.05, 0.0, 1.0});  // inside: hold starts
  EXPECT_TRUE(s.inside);
  EXPECT_NEAR(s.hold_remaining_s, 1.0, 1e-12);
  s = seq.Update(800 * kMs, {0.0, 0.05, 1.0});
  EXPECT_EQ(s.index, 0);
  EXPECT_NEAR(s.hold_remaining_s, 0.3, 1e-12);
  s = seq.Update(900 * kMs, {0.2, 0.0, 1.0});  // leaves: the hold restarts
  EXPECT_NEAR(s.hold_remaining_s, 1.0, 1e-12);
  seq.Update(1000 * kMs, {0.0, 0.0, 1.0});
  EXPECT_EQ(seq.Update(1900 * kMs, {0.0, 0.0, 1.0}).index, 0);
  s = seq.Update(2000 * kMs, {0.0, 0.0, 1.0});
  EXPECT_EQ(s.index, 1);
  EXPECT_THAT(s.reference.p_world, MatrixNear(Eigen::Vector3d(1.0, 0.0, 1.0), 0.0));
  EXPECT_EQ(s.reference.yaw_rad, 0.5);
  EXPECT_NEAR(s.distance_m, 1.0, 1e-12);
  EXPECT_FALSE(s.complete);
}

TEST(WaypointSequencer, TooFastDoesNotCountAsReached) {
  WaypointSequencer seq(TwoWaypoints());
  seq.Update(0, {0.0, 0.0, 1.0}, {0.5, 0.0, 0.0});  // flying through at 0.5 m/s
  EXPECT_FALSE(seq.state().inside);
  seq.Update(2000 * kMs, {0.0, 0.0, 1.0}, {0.5, 0.0, 0.0});
  EXPECT_EQ(seq.state().index, 0);
}

TEST(WaypointSequencer, CompletesAndKeepsTheLastReference) {
  WaypointSequencerOptions o;
  o.default_hold_time_s = 0.0;
  WaypointSequencer seq(TwoWaypoints(), o);
  seq.Update(0, {0.0, 0.0, 1.0});
  seq.Update(1000 * kMs, {0.0, 0.0, 1.0});
  EXPECT_EQ(seq.state().index, 1);
  const SequencerState s = seq.Update(1100 * kMs, {1.05, 0.0, 1.0});  // hold 0: reached at once
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(s.index, 1);
  EXPECT_THAT(seq.reference().p_world, MatrixNear(Eigen::Vector3d(1.0, 0.0, 1.0), 0.0));
  EXPECT_TRUE(seq.Update(1200 * kMs, {3.0, 0.0, 1.0}).complete);  // stays complete
  seq.Restart();
  EXPECT_FALSE(seq.complete());
  EXPECT_EQ(seq.state().index, 0);
}

TEST(WaypointSequencer, LoopsWhenAsked) {
  WaypointSequencerOptions o;
  o.default_hold_time_s = 0.0;
  o.loop = true;
  std::vector<Waypoint> w = TwoWaypoints();
  w[0].hold_time_s = 0.0;
  WaypointSequencer seq(w, o);
  seq.Update(0, {0.0, 0.0, 1.0});
  seq.Update(10 * kMs, {1.0, 0.0, 1.0});
  EXPECT_EQ(seq.state().index, 0);
  EXPECT_FALSE(seq.complete());
}

TEST(WaypointSequencer, IgnoresOlderTimesAndNonFinitePositions) {
  WaypointSequencer seq(TwoWaypoints());
  seq.Update(1000 * kMs, {0.0, 0.0, 1.0});
  seq.Update(500 * kMs, {0.0, 0.0, 1.0});                                        // ignored
  seq.Update(1500 * kMs, {std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0});  // ignored
  EXPECT_NEAR(seq.Update(1900 * kMs, {0.0, 0.0, 1.0}).hold_remaining_s, 0.1, 1e-12);
}

TEST(WaypointSequencer, RejectsEmptyAndNonFiniteWaypoints) {
  EXPECT_THAT([] { WaypointSequencer seq({}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("no waypoints")));
  std::vector<Waypoint> w = TwoWaypoints();
  w[1].p_world.x() = std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { WaypointSequencer seq(w); },
              ThrowsMessage<InvalidOptions>(HasSubstr("waypoint 1")));
  WaypointSequencerOptions o;
  o.default_acceptance_radius_m = 0.0;
  EXPECT_THAT([&] { WaypointSequencer seq(TwoWaypoints(), o); },
              ThrowsMessage<InvalidOptions>(HasSubstr("default_acceptance_radius_m")));
}

TEST(Missions, SquareHasTheCornersCounterClockwise) {
  SquareMissionOptions o;
  o.center_world = Eigen::Vector3d(1.0, 2.0, 1.5);
  o.side_m = 2.0;
  o.laps = 2;
  const std::vector<Waypoint> w = SquareMission(o);
  ASSERT_EQ(w.size(), 9u);
  EXPECT_THAT(w[0].p_world, MatrixNear(Eigen::Vector3d(0.0, 1.0, 1.5), 1e-12));
  EXPECT_THAT(w[1].p_world, MatrixNear(Eigen::Vector3d(2.0, 1.0, 1.5), 1e-12));
  EXPECT_THAT(w[2].p_world, MatrixNear(Eigen::Vector3d(2.0, 3.0, 1.5), 1e-12));
  EXPECT_THAT(w[3].p_world, MatrixNear(Eigen::Vector3d(0.0, 3.0, 1.5), 1e-12));
  EXPECT_THAT(w[8].p_world, MatrixNear(w[0].p_world, 0.0));
  o.side_m = -1.0;
  EXPECT_THAT([&] { SquareMission(o); }, ThrowsMessage<InvalidOptions>(HasSubstr("side_m")));
}

TEST(Missions, LawnmowerSpreadsLanesEvenly) {
  LawnmowerMissionOptions o;
  o.corner_world = Eigen::Vector3d(0.0, 0.0, 1.0);
  o.length_m = 3.0;
  o.width_m = 1.0;
  o.lane_spacing_m = 0.4;  // 3 gaps of 1/3 m
  const std::vector<Waypoint> w = LawnmowerMission(o);
  ASSERT_EQ(w.size(), 8u);
  EXPECT_THAT(w[0].p_world, MatrixNear(Eigen::Vector3d(0.0, 0.0, 1.0), 1e-12));
  EXPECT_THAT(w[1].p_world, MatrixNear(Eigen::Vector3d(3.0, 0.0, 1.0), 1e-12));
  EXPECT_THAT(w[2].p_world, MatrixNear(Eigen::Vector3d(3.0, 1.0 / 3.0, 1.0), 1e-12));
  EXPECT_THAT(w[3].p_world, MatrixNear(Eigen::Vector3d(0.0, 1.0 / 3.0, 1.0), 1e-12));
  EXPECT_THAT(w[7].p_world, MatrixNear(Eigen::Vector3d(0.0, 1.0, 1.0), 1e-12));
  o.lane_spacing_m = 0.5;  // exactly 2 gaps
  EXPECT_EQ(LawnmowerMission(o).size(), 6u);
}

TEST(Missions, HoverIsOneWaypointHeldForTheDuration) {
  const std::vector<Waypoint> w = HoverMission({0.0, 0.0, 1.0}, 5.0, 0.3);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].hold_time_s, 5.0);
  EXPECT_EQ(w[0].yaw_rad, 0.3);
  EXPECT_THROW(HoverMission({0.0, 0.0, 1.0}, -1.0), InvalidOptions);
}

TEST(Missions, PointMassFliesTheSquareToCompletion) {
  SquareMissionOptions square;
  square.center_world = Eigen::Vector3d(0.0, 0.0, 1.0);
  square.side_m = 1.0;
  WaypointSequencerOptions so;
  so.default_acceptance_radius_m = 0.05;
  so.default_hold_time_s = 0.3;
  WaypointSequencer seq(SquareMission(square), so);
  testing::PointMassQuadrotor vehicle({}, Eigen::Vector3d(-0.5, -0.5, 1.0));
  CascadedPositionController controller;
  int visited = 0;
  double t = 0.0;
  for (; t < 40.0 && !seq.complete(); t += 0.02) {
    vehicle.AdvanceTo(t);
    const VehicleState s = vehicle.State();
    const int before = seq.state().index;
    seq.Update(s.t_ns, s.p_world, s.v_world);
    visited += seq.state().index != before;
    vehicle.Send(t, controller.Update(s, seq.reference()).command);
  }
  EXPECT_TRUE(seq.complete());
  EXPECT_EQ(visited, 4);
  EXPECT_LT(t, 20.0);  // 4 m at <= 1 m/s plus holds and settling
  EXPECT_LT((vehicle.p() - Eigen::Vector3d(-0.5, -0.5, 1.0)).norm(), 0.05);
}

}  // namespace
}  // namespace mavis::control
