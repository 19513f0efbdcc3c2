// The cost of the toy-drone closed loop (pipelines/drone_flight.h):
//   BM_DroneControlStep/plan: one 40 ms control tick of the estimator and controller alone, as
//     the loop runs it after the scale is known: 8 navdata samples (200 Hz), a SLAM pose on
//     every 30 Hz frame (75 ms late), DroneEkf::Estimate(now), PathFollower::Update and
//     DroneEkf::SetCommand. Synthetic hover data, no rendering.
//   BM_DroneFlightLoop: the whole loop of scenarios/ardrone_hover.yaml shortened to a 4 s hover
//     (take-off, manoeuvre, hover, landing): counters per 30 Hz frame (rendering and physics,
//     SLAM) and per control tick (EKF, control). Needs OpenGL (skipped with the reason if not).

#include <cmath>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/control/path_follower.h"
#include "mavis/control/reference_path.h"
#include "mavis/fusion/drone_ekf.h"
#include "mavis/pipelines/drone_flight.h"
#include "mavis/pipelines/drone_flight_metrics.h"
#include "mavis/pipelines/drone_flight_scenario.h"

namespace {

using namespace mavis;

void BM_DroneControlStep(benchmark::State& state) {
  fusion::DroneEkfOptions o = pipelines::DroneFlightOptions::DefaultEkfOptions();
  o.plan = static_cast<fusion::DelayPlan>(state.range(0));
  fusion::DroneEkf ekf(o);
  ekf.Initialise(0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ekf.InitialiseScale(2.0, 0.02);
  control::PathFollower follower;
  const control::ReferencePath hover = control::HoverPath(Eigen::Vector3d(0, 0, 1), 1e6);
  Rng rng(1);
  const Timestamp nav_ns = 5'000'000;
  const Timestamp frame_ns = 33'333'333;
  const Timestamp latency_ns = 75'000'000;
  Timestamp t = 0;
  Timestamp next_nav = nav_ns;
  Timestamp next_frame = frame_ns;
  for (auto _ : state) {
    t += 40'000'000;
    for (; next_nav <= t; next_nav += nav_ns) {
      NavdataSample n;
      n.t_ns = next_nav;
      n.v_body = Eigen::Vector3d(rng.Gaussian(0, 0.05), rng.Gaussian(0, 0.05), 0);
      n.rpy_rad = Eigen::Vector3d(rng.Gaussian(0, 0.002), rng.Gaussian(0, 0.002), 0);
      n.altitude_m = 1.0 + rng.Gaussian(0, 0.01);
      ekf.AddNavdata(n, next_nav);
    }
    for (; next_frame + latency_ns <= t; next_frame += frame_ns) {
      fusion::SlamPoseMeasurement p;
      p.t_ns = next_frame;
      p.arrival_ns = next_frame + latency_ns;
      p.T_map_body =
          SE3d(SO3d(), Eigen::Vector3d(rng.Gaussian(0, 0.005), rng.Gaussian(0, 0.005), 0.5));
      ekf.AddSlamPose(p);
    }
    const fusion::DroneEstimate e = ekf.Estimate(t);
    const control::PathFollowerOutput out = follower.Update({.t_ns = t,
                                                             .p_world = e.p_world(),
                                                             .v_world = e.v_world(),
                                                             .R_world_body = e.R_world_body()},
                                                            hover.Sample(ToSeconds(t) + 0.1));
    ekf.SetCommand(t, {.roll = out.command.roll,
                       .pitch = out.command.pitch,
                       .yaw_rate = out.command.yaw_rate,
                       .gaz = out.command.gaz});
    benchmark::DoNotOptimize(out);
  }
  state.SetLabel(fusion::ToString(o.plan));
}
BENCHMARK(BM_DroneControlStep)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_DroneFlightLoop(benchmark::State& state) {
  const std::filesystem::path path =
      std::filesystem::path(MAVIS_SOURCE_DIR) / "scenarios" / "ardrone_hover.yaml";
  pipelines::DroneFlightScenario s = pipelines::LoadDroneFlightScenario(path);
  s.flight.path.hover_s = 4.0;
  for (auto _ : state) {
    try {
      const pipelines::DroneFlightResult r = pipelines::RunDroneFlight(s.scenario, s.flight);
      const pipelines::DroneFlightMetrics m = pipelines::ComputeDroneFlightMetrics(r, s.flight);
      const double frames = std::max(1, m.frames_processed);
      const double ticks = static_cast<double>(r.samples.size());
      state.counters["world_ms_per_frame"] = r.world_ms / frames;
      state.counters["slam_ms_per_frame"] = m.slam_ms_per_frame;
      state.counters["slam_ms_max"] = m.slam_ms_max;
      state.counters["ekf_ms_per_tick"] = r.ekf_ms / ticks;
      state.counters["control_ms_per_tick"] = r.control_ms / ticks;
      state.counters["simulated_s"] = r.simulated_s;
      state.counters["realtime_factor"] = r.simulated_s / r.wall_time_s;
    } catch (const InputError&) {
      throw;
    } catch (const UserError& e) {
      state.SkipWithError(e.what());
      return;
    }
  }
}
BENCHMARK(BM_DroneFlightLoop)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
