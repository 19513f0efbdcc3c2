// Cost of the feature stages on one thread: GridDetector on a fresh image, KltTracker pyramid
// construction, and tracking ~100 corners between two frames (shifted by 1.3, -0.7 px) with and
// without the forward-backward check. Args: image width (height = 3/4 width).

#include <map>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "mavis/features/feature_tracker.h"
#include "mavis/features/grid_detector.h"
#include "mavis/features/klt_tracker.h"
#include "test_images.h"

namespace mavis::features {
namespace {

struct Pair {
  cv::Mat a, b;
};

const Pair& Images(int width) {
  static std::map<int, Pair> cache;
  auto it = cache.find(width);
  if (it == cache.end()) {
    const int height = width * 3 / 4;
    Pair p{testing::WaveTexture(width, height, 3),
           testing::WaveTexture(width, height, 3, 1.3, -0.7)};
    it = cache.emplace(width, p).first;
  }
  return it->second;
}

void BM_GridDetect(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat& image = Images(static_cast<int>(state.range(0))).a;
  const GridDetector detector({.max_features = 100});
  size_t n = 0;
  for (auto _ : state) {
    const std::vector<Corner> corners = detector.Detect(image);
    n = corners.size();
    benchmark::DoNotOptimize(corners.data());
  }
  state.counters["corners"] = static_cast<double>(n);
}
BENCHMARK(BM_GridDetect)->Arg(160)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond);

void BM_KltPyramid(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat& image = Images(static_cast<int>(state.range(0))).a;
  const KltTracker klt;
  for (auto _ : state) benchmark::DoNotOptimize(klt.BuildPyramid(image).levels().data());
}
BENCHMARK(BM_KltPyramid)->Arg(160)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond);

void KltTrack(benchmark::State& state, bool forward_backward) {
  cv::setNumThreads(1);
  const Pair& images = Images(static_cast<int>(state.range(0)));
  KltTrackerOptions options;
  options.forward_backward_check = forward_backward;
  const KltTracker klt(options);
  const KltPyramid a = klt.BuildPyramid(images.a);
  const KltPyramid b = klt.BuildPyramid(images.b);
  std::vector<Eigen::Vector2d> points;
  for (const Corner& c : GridDetector({.max_features = 100}).Detect(images.a)) {
    points.push_back(c.uv_px);
  }
  for (auto _ : state) benchmark::DoNotOptimize(klt.Track(a, b, points).data());
  state.counters["points"] = static_cast<double>(points.size());
  state.counters["points/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * points.size()), benchmark::Counter::kIsRate);
}
void BM_KltTrack(benchmark::State& state) { KltTrack(state, false); }
void BM_KltTrackForwardBackward(benchmark::State& state) { KltTrack(state, true); }
BENCHMARK(BM_KltTrack)->Arg(160)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KltTrackForwardBackward)->Arg(160)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond);

// The whole FeatureTracker step (pyramid, forward-backward KLT, thinning, re-detection),
// alternating between the two images so every call tracks a real motion.
void BM_FeatureTrackerProcess(benchmark::State& state) {
  cv::setNumThreads(1);
  const Pair& images = Images(static_cast<int>(state.range(0)));
  FeatureTrackerOptions options;
  options.detector.max_features = 100;
  FeatureTracker tracker(options);
  tracker.Process(images.a);
  bool flip = true;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.Process(flip ? images.b : images.a).data());
    flip = !flip;
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FeatureTrackerProcess)->Arg(160)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mavis::features
