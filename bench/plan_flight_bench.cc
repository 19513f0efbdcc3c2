// The simulated Bebop 2 flying a capture plan (pipelines/plan_flight.h):
//   BM_FlyPlan100m: a lawnmower of 100 m at 5 m height (5 lanes of 18 m, 4 steps of 2.5 m),
//     a capture at every lane end. Counters: simulated seconds per wall second, the flight's
//     duration and length, tracking RMS and the estimate's drift at the end.

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "mavis/pipelines/plan_flight.h"

namespace {

using namespace mavis;

void BM_FlyPlan100m(benchmark::State& state) {
  const Eigen::Vector3d start(0.0, 0.0, 5.0);
  std::vector<Eigen::Vector3d> waypoints = {start};
  std::vector<SE3d> captures;
  for (int lane = 0; lane < 5; ++lane) {
    const double y = 2.5 * lane;
    const double x0 = lane % 2 == 0 ? 0.0 : 18.0;
    const double x1 = 18.0 - x0;
    if (lane > 0) waypoints.emplace_back(x0, y, 5.0);
    waypoints.emplace_back(x1, y, 5.0);
    captures.push_back(pipelines::CameraPose(
        waypoints.back(),
        {.body_yaw_rad = x1 > x0 ? 0.0 : std::acos(-1.0), .gimbal_pitch_rad = 1.2}));
  }
  const pipelines::PlanFlightOptions options;
  pipelines::PlanFlightResult r;
  double simulated_s = 0.0;
  for (auto _ : state) {
    r = pipelines::FlyPlan(start, waypoints, captures, options);
    simulated_s += r.duration_s;
    benchmark::DoNotOptimize(r.num_captured);
  }
  state.counters["sim_s_per_s"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
  state.counters["duration_s"] = r.duration_s;
  state.counters["length_m"] = r.length_m;
  state.counters["captured"] = r.num_captured;
  state.counters["tracking_rms_m"] = r.tracking_rms_m;
  state.counters["drift_m"] = r.final_drift_m;
}
BENCHMARK(BM_FlyPlan100m)->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();

}  // namespace
