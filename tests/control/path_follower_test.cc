#include "mavis/control/path_follower.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

namespace mavis::control {
namespace {

VehicleState At(Timestamp t_ns, const Eigen::Vector3d& p, double yaw = 0.0) {
  VehicleState s;
  s.t_ns = t_ns;
  s.p_world = p;
  s.R_world_body = SO3d::RotZ(yaw);
  return s;
}

PathSample Ref(const Eigen::Vector3d& p, double yaw = 0.0) {
  PathSample r;
  r.p_world = p;
  r.yaw_rad = yaw;
  return r;
}

TEST(PathFollower, CommandSignsFollowTheToyDroneInterface) {
  // Target ahead: pitch > 0 (nose down, accelerates +x).
  PathFollower ahead;
  EXPECT_GT(ahead.Update(At(1, {0, 0, 1}), Ref({0.5, 0, 1})).command.pitch, 0.0);
  // Target to the left (+y): roll < 0 (roll > 0 accelerates along -y).
  PathFollower left;
  EXPECT_LT(left.Update(At(1, {0, 0, 1}), Ref({0, 0.5, 1})).command.roll, 0.0);
  // Above: climb. Yaw target to the left: turn left.
  PathFollower up;
  const PathFollowerOutput o = up.Update(At(1, {0, 0, 1}), Ref({0, 0, 1.5}, 0.2));
  EXPECT_GT(o.command.gaz, 0.0);
  EXPECT_GT(o.command.yaw_rate, 0.0);
  // The error is rotated into the heading frame: facing +y, a target at +y is ahead.
  PathFollower rotated;
  const PathFollowerOutput r = rotated.Update(At(1, {0, 0, 1}, std::numbers::pi / 2),
                                              Ref({0, 0.5, 1}, std::numbers::pi / 2));
  EXPECT_GT(r.command.pitch, 0.0);
  EXPECT_NEAR(r.command.roll, 0.0, 1e-12);
  EXPECT_NEAR(r.error_body.x(), 0.5, 1e-12);
}

TEST(PathFollower, SaturatesAtTheTableLimit) {
  PathFollower f;
  const PathFollowerOutput o = f.Update(At(1, {0, 0, 1}), Ref({20, -20, 5}, 3.0));
  EXPECT_DOUBLE_EQ(o.command.pitch, 0.4);
  EXPECT_DOUBLE_EQ(o.command.roll, 0.4);
  EXPECT_DOUBLE_EQ(o.command.gaz, 0.4);
  EXPECT_DOUBLE_EQ(o.command.yaw_rate, 0.4);
}

TEST(PathFollower, VelocityFeedForwardHoldsTheModelSpeed) {
  // On the reference with its velocity: the command is the feed-forward 1 / (c2 c4) per m/s.
  PathFollower f;
  VehicleState s = At(1, {0, 0, 1});
  s.v_world = Eigen::Vector3d(0.4, 0, 0);
  PathSample ref = Ref({0, 0, 1});
  ref.v_world = Eigen::Vector3d(0.4, 0, 0);
  const PathFollowerOutput o = f.Update(s, ref);
  EXPECT_NEAR(o.command.pitch, 0.4 * ArDrone2PathFollowerOptions().velocity_feed_forward_xy, 1e-12);
  EXPECT_NEAR(o.command.roll, 0.0, 1e-12);
}

TEST(PathFollower, BadInputRepeatsThePreviousCommand) {
  PathFollower f;
  const ToyDroneSetpoint first = f.Update(At(10, {0, 0, 1}), Ref({0.2, 0, 1})).command;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const PathFollowerOutput bad = f.Update(At(20, {nan, 0, 1}), Ref({0.2, 0, 1}));
  EXPECT_EQ(bad.status, ControlStatus::kInvalidState);
  EXPECT_DOUBLE_EQ(bad.command.pitch, first.pitch);
  const PathFollowerOutput back = f.Update(At(5, {0, 0, 1}), Ref({0.2, 0, 1}));
  EXPECT_EQ(back.status, ControlStatus::kInvalidTime);
  EXPECT_DOUBLE_EQ(back.command.pitch, first.pitch);
}

}  // namespace
}  // namespace mavis::control
