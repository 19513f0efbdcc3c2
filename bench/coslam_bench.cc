// The CoSLAM step time (issue 9 target: 2 cameras at 640x480 processed at >= 10 Hz on 2 cores),
// on a fixed input rendered once at start: the first kSequenceS of scenarios/arena_orbit.yaml
// (two robots, one 640x480 camera each, 10 Hz), the robots driven by their orbit controllers
// on the simulator's truth, so that the frames do not depend on the estimator under test.
//   BM_CoSlamStep/<mode>: one CoSlamSystem with the scenario's options (start poses known) over
//     every frame, as fast as it goes. Counters: step mean / median / p90 (ms, front end
//     included, i.e. ProcessImages as the follow loop calls it), the per-stage means (front end,
//     pose, classify, grouping, mapping, BA: the BA stage is the time the step spends in it,
//     with the background mode the snapshot and the wait for a solve not yet done), and the
//     per-camera position RMS against the truth (a check that the faster modes track as well).
//     mode 0: bundle adjustment in the step (ba_in_background = false, the default); mode 1:
//     in the background.
// OpenCV runs on one thread; the per-stage table is printed after each run. The issue's "2
// cores": `taskset -c 0,1 bench_coslam`; one core: `taskset -c 0 bench_coslam`.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <opencv2/core/utility.hpp>

#include "mavis/base/errors.h"
#include "mavis/control/orbit_controller.h"
#include "mavis/coslam/co_slam_system.h"
#include "mavis/pipelines/follow_scenario.h"
#include "mavis/sim/world.h"

namespace {

using namespace mavis;

[[maybe_unused]] const int kSingleRenderThread = setenv("LP_NUM_THREADS", "1", 0);
constexpr double kSequenceS = 20.0;

std::filesystem::path ScenarioPath(const std::string& name) {
  const std::filesystem::path local = std::filesystem::path("scenarios") / name;
  if (std::filesystem::exists(local)) return local;
  return std::filesystem::path(MAVIS_SOURCE_DIR) / "scenarios" / name;
}

double YawOf(const SO3d& R) {
  const Eigen::Matrix3d m = R.matrix();
  return std::atan2(m(1, 0), m(0, 0));
}

struct Step {
  Timestamp t_ns = 0;
  std::vector<cv::Mat> images;         // one per robot
  std::vector<SE3d> T_world_cam_true;  // one per robot
};

struct Sequence {
  std::vector<std::shared_ptr<const CameraModel>> cameras;
  std::vector<std::optional<SE3d>> start_poses;
  pipelines::FollowOptions follow;
  std::vector<Step> steps;
  std::string error;
};

// The scenario's world, the robots' orbit controllers on the truth (the follow loop's
// `--controller-input truth`), every camera frame kept.
const Sequence& Rendered() {
  static const Sequence sequence = [] {
    Sequence s;
    try {
      const pipelines::FollowScenario fs =
          pipelines::LoadFollowScenario(ScenarioPath("arena_orbit.yaml"));
      s.follow = fs.follow;
      const sim::WorldOptions& wo = fs.scenario.world;
      std::vector<int> robots;
      for (std::size_t i = 0; i < wo.vehicles.size(); ++i) {
        if (wo.vehicles[i].kind == sim::VehicleKind::kGroundRobot &&
            !wo.vehicles[i].sensors.cameras.empty()) {
          robots.push_back(static_cast<int>(i));
        }
      }
      std::vector<const sim::CameraMount*> mounts;
      std::vector<std::unique_ptr<control::OrbitController>> controllers;
      for (int v : robots) {
        mounts.push_back(&wo.vehicles[v].sensors.cameras.front());
        s.cameras.push_back(mounts.back()->camera);
        controllers.push_back(std::make_unique<control::OrbitController>(s.follow.orbit));
      }
      sim::World world(sim::BuildScenarioScene(fs.scenario), wo);
      for (std::size_t r = 0; r < robots.size(); ++r) {
        s.start_poses.emplace_back(world.VehicleState(robots[r]).T_world_body *
                                   mounts[r]->T_body_cam);
      }
      const Timestamp period_ns = FromSeconds(1.0 / mounts[0]->rate_hz);
      const Timestamp end_ns = wo.start_ns + FromSeconds(kSequenceS);
      for (Timestamp t = wo.start_ns + period_ns; t <= end_ns; t += period_ns) {
        Step step;
        step.t_ns = t;
        step.images.resize(robots.size());
        for (sim::WorldMeasurement& m : world.StepTo(t)) {
          const auto* frame = std::get_if<ImageFrame>(&m.measurement);
          if (frame == nullptr) continue;
          for (std::size_t r = 0; r < robots.size(); ++r) {
            if (m.vehicle == robots[r] && m.sensor == mounts[r]->name) {
              step.images[r] = frame->image;
              step.t_ns = frame->t_ns;
            }
          }
        }
        const Eigen::Vector2d p_target = world.TargetPose(0, t).translation().head<2>();
        const Eigen::Vector2d v_target = world.TargetVelocity(0, t).head<2>();
        for (std::size_t r = 0; r < robots.size(); ++r) {
          const sim::KinematicState truth = world.VehicleState(robots[r]);
          step.T_world_cam_true.push_back(truth.T_world_body * mounts[r]->T_body_cam);
          control::OrbitRobotState state;
          state.p_world = truth.T_world_body.translation().head<2>();
          state.yaw_rad = YawOf(truth.T_world_body.rotation());
          state.speed_mps = truth.v_world.head<2>().norm();
          std::vector<Eigen::Vector2d> neighbours;
          for (std::size_t q = 0; q < robots.size(); ++q) {
            if (q != r) {
              neighbours.push_back(
                  world.VehicleState(robots[q]).T_world_body.translation().head<2>());
            }
          }
          const control::OrbitCommand c =
              controllers[r]->Update(state, p_target, neighbours, ToSeconds(period_ns), v_target);
          sim::UnicycleCommand command;
          if (c.status == control::OrbitStatus::kOk) {
            command = {.v_mps = c.v_mps, .omega_rad_s = c.omega_radps};
          }
          world.SendCommand(robots[r], command);
        }
        s.steps.push_back(std::move(step));
      }
      if (s.steps.empty()) s.error = "no frames rendered";
    } catch (const std::exception& e) {
      s.error = e.what();
    }
    return s;
  }();
  return sequence;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

using StageFn = double (*)(const coslam::CoSlamTimings&);
const std::vector<std::pair<std::string, StageFn>>& Stages() {
  static const std::vector<std::pair<std::string, StageFn>> stages = {
      {"front_end", [](const coslam::CoSlamTimings& t) { return t.front_end_ms; }},
      {"pose", [](const coslam::CoSlamTimings& t) { return t.pose_ms; }},
      {"classify", [](const coslam::CoSlamTimings& t) { return t.classify_ms; }},
      {"grouping", [](const coslam::CoSlamTimings& t) { return t.grouping_ms; }},
      {"mapping", [](const coslam::CoSlamTimings& t) { return t.mapping_ms; }},
      {"ba", [](const coslam::CoSlamTimings& t) { return t.ba_ms; }},
      {"target", [](const coslam::CoSlamTimings& t) { return t.target_ms; }},
      {"total", [](const coslam::CoSlamTimings& t) { return t.total_ms; }},
  };
  return stages;
}

void BM_CoSlamStep(benchmark::State& state) {
  const Sequence& seq = Rendered();
  if (!seq.error.empty()) {
    state.SkipWithError(seq.error.c_str());
    return;
  }
  const int mode = static_cast<int>(state.range(0));
  coslam::CoSlamOptions options = seq.follow.coslam;
  const char* mode_name = "bundle adjustment in the step";
  if (mode == 0) {
    options.ba_in_background = false;
  } else {
    options.ba_in_background = true;
    mode_name = "bundle adjustment in the background";
  }
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  std::vector<coslam::CoSlamStep> results;
  for (auto _ : state) {
    results.clear();
    coslam::CoSlamSystem system(seq.cameras, options, seq.follow.front_end);
    system.SetKnownStartPoses(seq.start_poses);
    for (const Step& s : seq.steps) results.push_back(system.ProcessImages(s.t_ns, s.images));
  }
  cv::setNumThreads(threads);

  // Per stage over the steps after the map exists (initialisation is one step of its own).
  std::size_t first = 0;
  while (first < results.size() && !results[first].initialised) ++first;
  ++first;
  fmt::print("\n{}: {} steps of 2 cameras at {}x{} ({} before the map)\n", mode_name,
             results.size(), seq.cameras[0]->width(), seq.cameras[0]->height(), first);
  fmt::print("  {:<11}{:>9}{:>9}{:>9}{:>9}\n", "stage", "mean", "median", "p90", "max");
  for (const auto& [name, fn] : Stages()) {
    std::vector<double> ms;
    for (std::size_t i = first; i < results.size(); ++i) ms.push_back(fn(results[i].timings));
    fmt::print("  {:<11}{:>9.2f}{:>9.2f}{:>9.2f}{:>9.2f}\n", name, Mean(ms), Quantile(ms, 0.5),
               Quantile(ms, 0.9), Quantile(ms, 1.0));
    state.counters[name + "_ms"] = Mean(ms);
    if (name == "total") {
      state.counters["total_median_ms"] = Quantile(ms, 0.5);
      state.counters["total_p90_ms"] = Quantile(ms, 0.9);
      state.counters["total_max_ms"] = Quantile(ms, 1.0);
    }
  }
  // Tracking quality against the truth (no alignment: the map is metric from the start poses).
  std::string rms_line;
  for (std::size_t c = 0; c < seq.cameras.size(); ++c) {
    double sum = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < results.size(); ++i) {
      const coslam::CameraResult& r = results[i].cameras[c];
      if (!r.pose_valid) continue;
      sum += (r.T_world_cam.translation() - seq.steps[i].T_world_cam_true[c].translation())
                 .squaredNorm();
      ++n;
    }
    const double rms = n > 0 ? std::sqrt(sum / n) : 0.0;
    state.counters[fmt::format("cam{}_rms_m", c)] = rms;
    state.counters[fmt::format("cam{}_tracked", c)] =
        static_cast<double>(n) / static_cast<double>(results.size());
    rms_line += fmt::format(" cam{} {:.3f} m ({} of {} steps)", c, rms, n, results.size());
  }
  int ba_runs = 0;
  for (const coslam::CoSlamStep& s : results) ba_runs += s.ba_ran ? 1 : 0;
  state.counters["ba_runs"] = ba_runs;
  fmt::print("  position RMS vs truth:{}; {} bundle adjustments applied\n", rms_line, ba_runs);
}
BENCHMARK(BM_CoSlamStep)
    ->ArgName("background")
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
