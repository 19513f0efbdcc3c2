#include "mavis/control/reference_path.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::control {
namespace {

constexpr double kRate = 100.0;

// Position and velocity continuous at the tick rate, speed and acceleration within limits, and
// the velocity the derivative of the position.
void ExpectSmooth(const ReferencePath& path, const ReferencePathOptions& o) {
  const auto ticks = path.SampleTicks(kRate);
  ASSERT_GT(ticks.size(), 10u);
  const double dt = 1.0 / kRate;
  double max_speed = 0.0;
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    const PathSample& a = ticks[i - 1];
    const PathSample& b = ticks[i];
    max_speed = std::max(max_speed, b.v_world.norm());
    EXPECT_LE((b.p_world - a.p_world).norm(), o.speed_mps * dt + 1e-9) << "t " << b.t_s;
    EXPECT_LE((b.v_world - a.v_world).norm(), o.max_accel_mps2 * std::sqrt(2.0) * dt + 1e-9)
        << "t " << b.t_s;
    const Eigen::Vector3d mean_v = 0.5 * (a.v_world + b.v_world);
    EXPECT_LE(((b.p_world - a.p_world) / dt - mean_v).norm(), 0.5 * o.max_accel_mps2 * dt + 1e-6)
        << "t " << b.t_s;
    EXPECT_LE(b.a_world.norm(), o.max_accel_mps2 * std::sqrt(2.0) + 1e-9);
  }
  EXPECT_LE(max_speed, o.speed_mps + 1e-12);
  EXPECT_GT(max_speed, 0.5 * o.speed_mps);
  EXPECT_NEAR(ticks.front().v_world.norm(), 0.0, 1e-12);
  EXPECT_NEAR(path.Sample(path.duration_s()).v_world.norm(), 0.0, 1e-9);
}

TEST(ReferencePath, SquareIsSmoothAndRoundsItsCorners) {
  const ReferencePathOptions o{.speed_mps = 0.4, .max_accel_mps2 = 0.4, .corner_radius_m = 0.3};
  const ReferencePath path = SquarePath(Eigen::Vector3d(0, 0, 1), 2.0, 1, o);
  ExpectSmooth(path, o);
  // Closed: ends where it started, on the first corner.
  EXPECT_LT((path.Sample(0.0).p_world - Eigen::Vector3d(-1, -1, 1)).norm(), 1e-12);
  EXPECT_LT((path.Sample(path.duration_s()).p_world - Eigen::Vector3d(-1, -1, 1)).norm(), 1e-9);
  // Three rounded corners: the length is 8 m minus 3 (2 r - pi r / 2).
  const double r = 0.3;
  EXPECT_NEAR(path.length_m(), 8.0 - 3.0 * (2.0 * r - std::numbers::pi * r / 2.0), 1e-9);
  // The rounded corner passes r (sqrt(2) - 1) from the corner (1, -1).
  double closest = 1e9;
  for (const PathSample& s : path.SampleTicks(kRate)) {
    closest = std::min(closest, (s.p_world - Eigen::Vector3d(1, -1, 1)).norm());
  }
  EXPECT_NEAR(closest, r * (std::sqrt(2.0) - 1.0), 2e-3);
}

TEST(ReferencePath, CircleKeepsItsRadiusAndLimitsCentripetalAcceleration) {
  const ReferencePathOptions o{.speed_mps = 0.8, .max_accel_mps2 = 0.4};
  const ReferencePath path = ReferencePath::Circle(Eigen::Vector3d(1, 2, 1.5), 1.0, 1.0, o);
  ExpectSmooth(path, {.speed_mps = std::sqrt(0.4), .max_accel_mps2 = 0.4});
  for (const PathSample& s : path.SampleTicks(kRate)) {
    EXPECT_NEAR((s.p_world - Eigen::Vector3d(1, 2, 1.5)).norm(), 1.0, 1e-12);
    EXPECT_NEAR(s.v_world.dot(s.p_world - Eigen::Vector3d(1, 2, 1.5)), 0.0, 1e-12);
  }
  EXPECT_NEAR(path.length_m(), 2.0 * std::numbers::pi, 1e-12);
}

TEST(ReferencePath, DiagonalStopsAtEachEndAndDiamondIsSmooth) {
  const ReferencePathOptions o{.speed_mps = 0.5, .max_accel_mps2 = 0.5};
  const ReferencePath diag = DiagonalPath({0, 0, 1}, {1.5, 1.5, 1}, 2, o);
  ExpectSmooth(diag, o);
  EXPECT_NEAR(diag.length_m(), 4.0 * 1.5 * std::sqrt(2.0), 1e-9);
  // At rest on the far end between the legs (the nearest tick is within half a tick of it).
  bool stopped_at_b = false;
  for (const PathSample& s : diag.SampleTicks(kRate)) {
    if ((s.p_world - Eigen::Vector3d(1.5, 1.5, 1)).norm() < 1e-4 && s.v_world.norm() < 0.003) {
      stopped_at_b = true;
    }
  }
  EXPECT_TRUE(stopped_at_b);
  ExpectSmooth(DiamondPath({0, 0, 1}, 1.0, 1, o), o);
}

TEST(ReferencePath, AnyWaypointListWithHoldsAndHover) {
  const ReferencePathOptions o{
      .speed_mps = 0.3, .max_accel_mps2 = 0.3, .start_hold_s = 2.0, .end_hold_s = 1.0};
  const ReferencePath path =
      ReferencePath::FromWaypoints({{0, 0, 1}, {1, 0, 1}, {1, 1, 1.5}, {2, 1, 1.5}}, o);
  ExpectSmooth(path, o);
  EXPECT_LT((path.Sample(1.9).p_world - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((path.Sample(path.duration_s() - 0.5).p_world - Eigen::Vector3d(2, 1, 1.5)).norm(),
            1e-9);
  const ReferencePath hover = HoverPath({0.5, 0.5, 1.0}, 10.0, 0.3);
  EXPECT_DOUBLE_EQ(hover.duration_s(), 10.0);
  EXPECT_EQ(hover.Sample(5.0).p_world, Eigen::Vector3d(0.5, 0.5, 1.0));
  EXPECT_DOUBLE_EQ(hover.Sample(5.0).yaw_rad, 0.3);
  EXPECT_EQ(hover.SampleTicks(25.0).size(), 251u);
}

TEST(ReferencePath, RejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ReferencePath::FromWaypoints({}), InvalidOptions);
  EXPECT_THROW(ReferencePath::FromWaypoints({{0, 0, 0}, {nan, 0, 0}}), InvalidOptions);
  EXPECT_THROW(ReferencePath::FromWaypoints({{0, 0, 0}}, {.speed_mps = 0.0}), InvalidOptions);
  EXPECT_THROW(ReferencePath::Circle({0, 0, 0}, -1.0, 1.0), InvalidOptions);
  EXPECT_THROW(SquarePath({0, 0, 0}, 1.0, 0), InvalidOptions);
}

}  // namespace
}  // namespace mavis::control
