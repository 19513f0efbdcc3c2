// The ch. 3 figures of speed (DESIGN.md section 5: >= 500 frames/s at 160x120, >= 150 at
// 320x240, on one core):
//   BM_NavigatorPerFrame/160 and /320: the onboard estimator (FlowNavigator: AHRS + VO + KF) on
//     a recorded 3 s stream of the 50 g quadrotor flying a lawnmower at 0.6 m/s over the floor
//     scene at 1 m (scenarios/floor_lawnmower.yaml, its downward camera at that resolution,
//     60 Hz; IMU 200 Hz; sonar 25 Hz). One iteration plays the whole stream through a fresh
//     navigator; items/s is frames/s. Counters vo_ms / kf_ms: the mean per-frame VO and
//     AHRS + KF times; ok: the share of frames with a velocity.
//   BM_ClosedLoop: `mavis fly scenarios/ultralight_hover.yaml` for 3 simulated seconds (render,
//     estimator, controller); counter sim_s_per_s = simulated seconds per wall second.
// Rendering uses one llvmpipe thread (LP_NUM_THREADS=1 unless set); the per-frame benchmark
// runs OpenCV on one thread.

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include "mavis/base/errors.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/pipelines/vo_flight.h"
#include "mavis/pipelines/vo_flight_scenario.h"
#include "mavis/sim/scenario.h"
#include "mavis/sim/world.h"

namespace {

using namespace mavis;

[[maybe_unused]] const int kSingleRenderThread = setenv("LP_NUM_THREADS", "1", 0);

std::filesystem::path Scenario(const std::string& name) {
  const std::filesystem::path local = std::filesystem::path("scenarios") / name;
  if (std::filesystem::exists(local)) return local;
  return std::filesystem::path(MAVIS_SOURCE_DIR) / "scenarios" / name;
}

struct Recording {
  CameraCalibration camera;
  std::vector<Measurement> stream;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  SO3d R0;
  int num_frames = 0;
  std::string error;
};

// 3 s of the lawnmower flight with the downward camera at width x (width * 3/4), 90 deg across.
Recording Record(int width) {
  Recording r;
  try {
    sim::Scenario scenario = sim::LoadScenarioYaml(Scenario("floor_lawnmower.yaml"));
    sim::VehicleOptions& v = scenario.world.vehicles.at(0);
    sim::CameraMount& mount = v.sensors.cameras.at(0);
    const int height = width * 3 / 4;
    CameraParameters p;
    p.camera_model = "pinhole";
    p.distortion_model = "none";
    p.intrinsics = {0.5 * width, 0.5 * width, 0.5 * (width - 1), 0.5 * (height - 1)};
    p.width = width;
    p.height = height;
    mount.camera = CreateCamera(p);
    r.camera = mount.calibration();
    sim::World world(sim::BuildScenarioScene(scenario), scenario.world);
    // Start 2 s in, where the vehicle cruises.
    world.StepTo(2'000'000'000);
    const sim::KinematicState s = world.VehicleState(0);
    r.p0 = s.T_world_body.translation();
    r.R0 = s.T_world_body.rotation();
    for (sim::WorldMeasurement& m : world.StepTo(5'000'000'000)) {
      if (std::holds_alternative<GroundTruthSample>(m.measurement)) continue;
      if (std::holds_alternative<ImageFrame>(m.measurement)) ++r.num_frames;
      r.stream.push_back(std::move(m.measurement));
    }
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

void BM_NavigatorPerFrame(benchmark::State& state) {
  static std::vector<std::unique_ptr<Recording>> cache(2);
  const int width = static_cast<int>(state.range(0));
  std::unique_ptr<Recording>& rec = cache[width == 160 ? 0 : 1];
  if (!rec) rec = std::make_unique<Recording>(Record(width));
  if (!rec->error.empty()) {
    state.SkipWithError(rec->error.c_str());
    return;
  }
  // One core: OpenCV's own thread pool (KLT, pyramids) off.
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  double vo_ms = 0.0, kf_ms = 0.0;
  int frames = 0, ok = 0;
  const Timestamp t0 = TimestampOf(rec->stream.front()) - 1;
  for (auto _ : state) {
    pipelines::FlowNavigator nav(rec->camera);
    nav.Initialise(t0, rec->p0, rec->R0, /*level_from_accelerometer=*/false);
    for (const Measurement& m : rec->stream) {
      nav.Add(m);
      for (const pipelines::NavigatorFrame& f : nav.Process()) {
        vo_ms += f.vo_ms;
        kf_ms += f.kf_ms;
        ++frames;
        if (f.kf_status.has_value()) ++ok;
      }
    }
    benchmark::DoNotOptimize(nav.Estimate());
  }
  cv::setNumThreads(threads);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * rec->num_frames);
  state.counters["vo_ms"] = frames > 0 ? vo_ms / frames : 0.0;
  state.counters["kf_ms"] = frames > 0 ? kf_ms / frames : 0.0;
  state.counters["ok"] = frames > 0 ? static_cast<double>(ok) / frames : 0.0;
}
BENCHMARK(BM_NavigatorPerFrame)->Arg(160)->Arg(320)->Unit(benchmark::kMillisecond);

void BM_ClosedLoop(benchmark::State& state) {
  pipelines::FlightScenario flight;
  try {
    pipelines::ScenarioOverrides overrides;
    overrides.duration_s = 3.0;
    flight = pipelines::LoadFlightScenario(Scenario("ultralight_hover.yaml"), overrides);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  double simulated = 0.0, wall = 0.0;
  for (auto _ : state) {
    try {
      const pipelines::VoFlightResult r = pipelines::RunVoFlight(flight.scenario, flight.flight);
      simulated += r.simulated_s;
      wall += r.wall_time_s - r.setup_time_s;
    } catch (const UserError& e) {
      state.SkipWithError(e.what());
      return;
    }
  }
  state.counters["sim_s_per_s"] = wall > 0 ? simulated / wall : 0.0;
}
BENCHMARK(BM_ClosedLoop)->Unit(benchmark::kSecond)->Iterations(2);

}  // namespace
