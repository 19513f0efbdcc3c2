// The path follower flying the simulated AR.Drone 2 (`ardrone2` preset: 100 ms command
// latency, its autopilot shaped to the identified c1..c8 model) on ground-truth state: the
// "controller fed ground truth" bound of the closed-loop flights.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/control/path_follower.h"
#include "mavis/control/reference_path.h"
#include "mavis/sim/quadrotor.h"

namespace mavis::control {
namespace {

struct TrackingResult {
  double rms_m = 0.0;
  double max_m = 0.0;
  double max_command = 0.0;
};

TrackingResult FlyOnGroundTruth(const ReferencePath& path, double rate_hz) {
  sim::QuadrotorOptions qo;
  qo.start_on_ground = false;
  qo.T_world_body_initial = SE3d(SO3d::RotZ(path.Sample(0.0).yaw_rad), path.Sample(0.0).p_world);
  sim::Quadrotor drone(sim::ArDrone2(), qo);
  PathFollower follower;
  const Timestamp dt_ns = FromSeconds(1.0 / rate_hz);
  TrackingResult r;
  double sum_sq = 0.0;
  int n = 0;
  for (Timestamp t = 0; ToSeconds(t) <= path.duration_s(); t += dt_ns) {
    drone.AdvanceTo(t);
    const sim::QuadrotorState& s = drone.state();
    const PathSample ref = path.Sample(ToSeconds(t));
    const double e = (s.p_world - ref.p_world).norm();
    sum_sq += e * e;
    ++n;
    r.max_m = std::max(r.max_m, e);
    const VehicleState state{
        .t_ns = t, .p_world = s.p_world, .v_world = s.v_world, .R_world_body = s.R_world_body};
    // The command acts one command latency later: aim at the reference of that time.
    const PathFollowerOutput out =
        follower.Update(state, path.Sample(ToSeconds(t) + drone.params().command_latency_s));
    EXPECT_EQ(out.status, ControlStatus::kOk);
    const ToyDroneSetpoint& c = out.command;
    r.max_command = std::max({r.max_command, std::abs(c.roll), std::abs(c.pitch)});
    drone.SendCommand(
        t, sim::ToyDroneCommand{
               .roll = c.roll, .pitch = c.pitch, .yaw_rate = c.yaw_rate, .vertical_speed = c.gaz});
  }
  r.rms_m = std::sqrt(sum_sq / n);
  return r;
}

TEST(PathFollowerOnArDrone2, FliesTheTwoMetreSquareOnGroundTruth) {
  ReferencePathOptions o;
  o.speed_mps = 0.4;
  o.max_accel_mps2 = 0.4;
  o.corner_radius_m = 0.3;
  o.end_hold_s = 3.0;
  const ReferencePath square = SquarePath(Eigen::Vector3d(0, 0, 1.2), 2.0, 1, o);
  const TrackingResult r = FlyOnGroundTruth(square, 25.0);
  RecordProperty("rms_m", std::to_string(r.rms_m));
  RecordProperty("max_m", std::to_string(r.max_m));
  EXPECT_LT(r.rms_m, 0.10);
  EXPECT_LT(r.max_m, 0.25);
}

TEST(PathFollowerOnArDrone2, FliesTheUnitCircleAndHovers) {
  ReferencePathOptions o;
  o.speed_mps = 0.4;
  o.max_accel_mps2 = 0.4;
  o.end_hold_s = 3.0;
  const TrackingResult circle =
      FlyOnGroundTruth(ReferencePath::Circle(Eigen::Vector3d(0, 0, 1.2), 1.0, 1.0, o), 25.0);
  EXPECT_LT(circle.rms_m, 0.10);
  EXPECT_LT(circle.max_m, 0.25);
  const TrackingResult hover = FlyOnGroundTruth(HoverPath(Eigen::Vector3d(0, 0, 1), 10.0), 25.0);
  EXPECT_LT(hover.rms_m, 0.01);
}

}  // namespace
}  // namespace mavis::control
