// The ch. 4 figures of speed (issue targets: tracking <= 8 ms median per 752x480 frame on one
// core, mapping keeping up at 20 Hz), on a sequence rendered at start: the first 10 s of
// scenarios/room_slam_medium.yaml with its forward camera replaced by EuRoC cam0's model
// (752x480, radial-tangential, 20 Hz).
//   BM_SlamTracking: the system with its mapping thread, frames handed over at the camera's
//     20 Hz (the tracking thread sleeps until each frame is due, as on the vehicle). Counters:
//     per-frame total and per-stage median / p90 (ms), the wait for the mapping thread at the
//     end (flush_ms: its backlog) and keyframes per second.
//   BM_SlamSingleThread: the same frames as fast as possible with mapping inline; the mapping
//     cost per keyframe (keyframe stage of keyframe frames: median, p90, max) and the share of
//     one core the mapping needs at 20 Hz (mapping_core_share < 1: it keeps up).
// OpenCV runs on one thread; the per-stage table is printed after each run. Pin with
// `taskset -c 0` (single thread) or `taskset -c 0,1` (tracking + mapping).

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <opencv2/core/utility.hpp>

#include "mavis/base/errors.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/sim/scenario.h"
#include "mavis/sim/world.h"
#include "mavis/slam/slam_system.h"

namespace {

using namespace mavis;

[[maybe_unused]] const int kSingleRenderThread = setenv("LP_NUM_THREADS", "1", 0);
constexpr double kSequenceS = 10.0;

std::filesystem::path ScenarioPath(const std::string& name) {
  const std::filesystem::path local = std::filesystem::path("scenarios") / name;
  if (std::filesystem::exists(local)) return local;
  return std::filesystem::path(MAVIS_SOURCE_DIR) / "scenarios" / name;
}

struct Sequence {
  std::shared_ptr<const CameraModel> camera;
  std::vector<ImageFrame> frames;
  std::string error;
};

const Sequence& Rendered() {
  static const Sequence sequence = [] {
    Sequence s;
    try {
      sim::Scenario scenario = sim::LoadScenarioYaml(ScenarioPath("room_slam_medium.yaml"));
      sim::CameraMount& mount = scenario.world.vehicles.at(0).sensors.cameras.at(0);
      CameraParameters p;
      p.camera_model = "pinhole";
      p.distortion_model = "radtan";
      p.intrinsics = {458.654, 457.296, 367.215, 248.375};
      p.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
      p.width = 752;
      p.height = 480;
      mount.camera = CreateCamera(p);
      s.camera = mount.camera;
      sim::World world(sim::BuildScenarioScene(scenario), scenario.world);
      for (sim::WorldMeasurement& m : world.StepTo(FromSeconds(kSequenceS))) {
        if (auto* f = std::get_if<ImageFrame>(&m.measurement)) s.frames.push_back(std::move(*f));
      }
      if (s.frames.empty()) s.error = "no frames rendered";
    } catch (const std::exception& e) {
      s.error = e.what();
    }
    return s;
  }();
  return sequence;
}

// CPU time of the calling thread: on a shared machine the wall clock of a stage also counts the
// time other processes held the core, its CPU time does not.
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

using StageFn = double (*)(const slam::StageTimings&);
const std::vector<std::pair<std::string, StageFn>>& Stages() {
  static const std::vector<std::pair<std::string, StageFn>> stages = {
      {"undistort", [](const slam::StageTimings& t) { return t.undistort_ms; }},
      {"klt", [](const slam::StageTimings& t) { return t.klt_ms; }},
      {"pose", [](const slam::StageTimings& t) { return t.pose_ms; }},
      {"keyframe", [](const slam::StageTimings& t) { return t.keyframe_ms; }},
      {"refind", [](const slam::StageTimings& t) { return t.refind_ms; }},
      {"initialise", [](const slam::StageTimings& t) { return t.initialise_ms; }},
      {"relocalise", [](const slam::StageTimings& t) { return t.relocalise_ms; }},
      {"total", [](const slam::StageTimings& t) { return t.total_ms; }},
  };
  return stages;
}

// Per stage over the tracked frames: median and p90 (printed and returned as counters).
void Breakdown(const std::string& title, const std::vector<slam::FrameResult>& results,
               benchmark::State& state) {
  fmt::print("\n{} ({} frames, {} tracked)\n  {:<11}{:>9}{:>9}{:>9}{:>8}\n", title, results.size(),
             std::count_if(results.begin(), results.end(),
                           [](const slam::FrameResult& f) {
                             return f.state == slam::TrackingState::kTracking;
                           }),
             "stage", "median", "p90", "max", "frames");
  for (const auto& [name, fn] : Stages()) {
    std::vector<double> ms;
    for (const slam::FrameResult& f : results) {
      if (f.state == slam::TrackingState::kTracking && fn(f.timings) > 0.0) {
        ms.push_back(fn(f.timings));
      }
    }
    fmt::print("  {:<11}{:>9.2f}{:>9.2f}{:>9.2f}{:>8}\n", name, Quantile(ms, 0.5),
               Quantile(ms, 0.9), Quantile(ms, 1.0), ms.size());
    state.counters[name + "_median_ms"] = Quantile(ms, 0.5);
    if (name == "total") state.counters["total_p90_ms"] = Quantile(ms, 0.9);
  }
}

void BM_SlamTracking(benchmark::State& state) {
  const Sequence& seq = Rendered();
  if (!seq.error.empty()) {
    state.SkipWithError(seq.error.c_str());
    return;
  }
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  std::vector<slam::FrameResult> results;
  std::vector<double> cpu_ms;
  double flush_ms = 0.0;
  std::size_t keyframes = 0;
  for (auto _ : state) {
    results.clear();
    cpu_ms.clear();
    slam::SlamOptions options;
    options.mapping_thread = true;
    slam::SlamSystem system(seq.camera, options);
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    for (const ImageFrame& f : seq.frames) {
      std::this_thread::sleep_until(start +
                                    std::chrono::nanoseconds(f.t_ns - seq.frames.front().t_ns));
      const double cpu0 = ThreadCpuMs();
      results.push_back(system.ProcessFrame(f.t_ns, f.image));
      cpu_ms.push_back(ThreadCpuMs() - cpu0);
    }
    const Clock::time_point flush = Clock::now();
    system.Flush();
    flush_ms = std::chrono::duration<double, std::milli>(Clock::now() - flush).count();
    keyframes = system.Keyframes().size();
  }
  cv::setNumThreads(threads);
  Breakdown("tracking thread at 20 Hz, mapping thread alongside", results, state);
  std::vector<double> tracked_cpu_ms;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (results[i].state == slam::TrackingState::kTracking) tracked_cpu_ms.push_back(cpu_ms[i]);
  }
  state.counters["cpu_median_ms"] = Quantile(tracked_cpu_ms, 0.5);
  state.counters["cpu_p90_ms"] = Quantile(tracked_cpu_ms, 0.9);
  fmt::print(
      "  tracking thread CPU time per tracked frame: median {:.2f} ms, p90 {:.2f} ms, max "
      "{:.2f} ms (target: median <= 8 ms)\n",
      Quantile(tracked_cpu_ms, 0.5), Quantile(tracked_cpu_ms, 0.9), Quantile(tracked_cpu_ms, 1.0));
  state.counters["flush_ms"] = flush_ms;
  state.counters["keyframes_per_s"] = static_cast<double>(keyframes) / kSequenceS;
  fmt::print("  mapping backlog at the end: {:.1f} ms; {} keyframes in {:.0f} s\n", flush_ms,
             keyframes, kSequenceS);
}
BENCHMARK(BM_SlamTracking)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SlamSingleThread(benchmark::State& state) {
  const Sequence& seq = Rendered();
  if (!seq.error.empty()) {
    state.SkipWithError(seq.error.c_str());
    return;
  }
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  std::vector<slam::FrameResult> results;
  for (auto _ : state) {
    results.clear();
    slam::SlamOptions options;
    options.mapping_thread = false;
    slam::SlamSystem system(seq.camera, options);
    for (const ImageFrame& f : seq.frames) results.push_back(system.ProcessFrame(f.t_ns, f.image));
  }
  cv::setNumThreads(threads);
  Breakdown("single thread, mapping inline", results, state);
  std::vector<double> mapping_ms;
  double sum = 0.0;
  for (const slam::FrameResult& f : results) {
    if (!f.is_keyframe) continue;
    mapping_ms.push_back(f.timings.keyframe_ms);
    sum += f.timings.keyframe_ms;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(seq.frames.size()));
  state.counters["mapping_median_ms"] = Quantile(mapping_ms, 0.5);
  state.counters["mapping_p90_ms"] = Quantile(mapping_ms, 0.9);
  state.counters["mapping_max_ms"] = Quantile(mapping_ms, 1.0);
  state.counters["mapping_core_share"] = sum * 1e-3 / kSequenceS;
  fmt::print(
      "  mapping per keyframe: median {:.1f} ms, p90 {:.1f} ms, max {:.1f} ms over {} keyframes; "
      "{:.0f} % of one core at 20 Hz\n",
      Quantile(mapping_ms, 0.5), Quantile(mapping_ms, 0.9), Quantile(mapping_ms, 1.0),
      mapping_ms.size(), 100.0 * sum * 1e-3 / kSequenceS);
}
BENCHMARK(BM_SlamSingleThread)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
