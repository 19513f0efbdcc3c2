// Controller throughput: PID steps, cascaded position-controller updates and sequencer updates
// per second.

#include <cmath>

#include <benchmark/benchmark.h>

#include "mavis/control/cascaded_position_controller.h"
#include "mavis/control/missions.h"
#include "mavis/control/path_follower.h"
#include "mavis/control/pid.h"
#include "mavis/control/reference_path.h"
#include "mavis/control/waypoint_sequencer.h"

namespace {

using namespace mavis;
using namespace mavis::control;

void BM_PidUpdate(benchmark::State& state) {
  PidOptions o;
  o.kp = 2.0;
  o.ki = 1.0;
  o.kd = 0.1;
  o.output_min = -1.0;
  o.output_max = 1.0;
  Pid pid(o);
  double y = 0.0;
  for (auto _ : state) {
    const double u = pid.Update(1.0, y, 0.001).output;
    y += 0.001 * (u - y);
    benchmark::DoNotOptimize(y);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PidUpdate);

void BM_CascadedControllerUpdate(benchmark::State& state) {
  CascadedPositionController c;
  VehicleState s;
  s.p_world = Eigen::Vector3d(0.0, 0.0, 1.0);
  s.R_world_body = SO3d::RotZ(0.3) * SO3d::RotX(0.05);
  PositionReference r;
  r.p_world = Eigen::Vector3d(1.0, 0.5, 1.2);
  for (auto _ : state) {
    s.t_ns += 20'000'000;
    s.p_world.x() = 0.5 + 0.5 * std::sin(1e-9 * static_cast<double>(s.t_ns));
    benchmark::DoNotOptimize(c.Update(s, r));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CascadedControllerUpdate);

void BM_WaypointSequencerUpdate(benchmark::State& state) {
  WaypointSequencer seq(LawnmowerMission({}), {.loop = true});
  Timestamp t = 0;
  for (auto _ : state) {
    t += 20'000'000;
    benchmark::DoNotOptimize(seq.Update(t, seq.reference().p_world));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_WaypointSequencerUpdate);

// One tick of the toy-drone path follower on a sampled reference.
void BM_PathFollowerUpdate(benchmark::State& state) {
  PathFollower f;
  const ReferencePath path = SquarePath(Eigen::Vector3d(0, 0, 1), 2.0);
  VehicleState s;
  double t = 0.0;
  for (auto _ : state) {
    t += 0.04;
    s.t_ns = FromSeconds(t);
    const PathSample ref = path.Sample(std::fmod(t, path.duration_s()));
    benchmark::DoNotOptimize(f.Update(s, ref));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PathFollowerUpdate);

}  // namespace
