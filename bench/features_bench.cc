// Cost of the feature stages on one thread: GridDetector on a fresh image, KltTracker pyramid
// construction, and tracking ~100 corners between two frames (shifted by 1.3, -0.7 px) with and
// without the forward-backward check. Args: image width (height = 3/4 width).
// Then the relocalisation/SfM pieces: ORB descriptors at 500 points of a 752x480 image, FAST+ORB
// detect-and-describe, SIFT with 2000 features at 640x368, brute-force matching of 1000 x 1000
// ORB and SIFT descriptors, guided matching, gain-compensated KLT of 300 points through an
// exposure jump, thumbnails; AprilTag detection of three markers in a textured 640x480 image.

#include <algorithm>
#include <map>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/features/april_tag.h"
#include "mavis/features/feature_tracker.h"
#include "mavis/features/grid_detector.h"
#include "mavis/features/klt_tracker.h"
#include "mavis/features/matcher.h"
#include "mavis/features/orb.h"
#include "mavis/features/sift.h"
#include "mavis/features/thumbnail.h"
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

const cv::Mat& Texture(int width, int height) {
  static std::map<std::pair<int, int>, cv::Mat> cache;
  auto it = cache.find({width, height});
  if (it == cache.end()) {
    it =
        cache.emplace(std::pair{width, height}, testing::MultiScaleTexture(width, height, 5)).first;
  }
  return it->second;
}

void BM_OrbDescribe500(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat& image = Texture(752, 480);
  GridDetectorOptions grid;
  grid.method = CornerMethod::kFast;
  grid.max_features = 500;
  grid.border_px = kOrbBorderPx;
  std::vector<Eigen::Vector2d> uv;
  for (const Corner& c : GridDetector(grid).Detect(image)) uv.push_back(c.uv_px);
  for (auto _ : state) benchmark::DoNotOptimize(ComputeOrbDescriptors(image, uv).descriptors.data);
  state.counters["points"] = static_cast<double>(uv.size());
}
BENCHMARK(BM_OrbDescribe500)->Unit(benchmark::kMillisecond);

void BM_OrbDetectAndDescribe(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat& image = Texture(752, 480);
  size_t n = 0;
  for (auto _ : state) {
    const OrbFeatures f = DetectAndDescribeOrb(image, {.max_features = 1000});
    n = f.keypoints.size();
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.counters["features"] = static_cast<double>(n);
}
BENCHMARK(BM_OrbDetectAndDescribe)->Unit(benchmark::kMillisecond);

void BM_Sift2000(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat& image = Texture(640, 368);
  size_t n = 0;
  for (auto _ : state) {
    const SiftFeatures f = DetectSift(image, {.max_features = 2000});
    n = f.keypoints.size();
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.counters["features"] = static_cast<double>(n);
}
BENCHMARK(BM_Sift2000)->Unit(benchmark::kMillisecond);

// Two descriptor sets of 1000 rows each from two views of one texture.
struct DescriptorSets {
  cv::Mat orb_a, orb_b, sift_a, sift_b;
  std::vector<Eigen::Vector2d> uv_a, uv_b;
};

const DescriptorSets& Sets() {
  static const DescriptorSets sets = [] {
    const cv::Mat& a = Texture(752, 480);
    const cv::Mat b = testing::Shifted(a, 3.0, -2.0);
    DescriptorSets s;
    const OrbFeatures fa = DetectAndDescribeOrb(a, {.max_features = 1000});
    const OrbFeatures fb = DetectAndDescribeOrb(b, {.max_features = 1000});
    s.orb_a = fa.descriptors.rowRange(0, std::min(1000, fa.descriptors.rows)).clone();
    s.orb_b = fb.descriptors.rowRange(0, std::min(1000, fb.descriptors.rows)).clone();
    for (int i = 0; i < s.orb_a.rows; ++i)
      s.uv_a.push_back(fa.keypoints[i].uv_px + Eigen::Vector2d(3, -2));
    for (int i = 0; i < s.orb_b.rows; ++i) s.uv_b.push_back(fb.keypoints[i].uv_px);
    s.sift_a = DetectSift(a, {.max_features = 1000}).descriptors;
    s.sift_b = DetectSift(b, {.max_features = 1000}).descriptors;
    return s;
  }();
  return sets;
}

void BM_MatchBinary1000(benchmark::State& state) {
  const DescriptorSets& s = Sets();
  size_t n = 0;
  for (auto _ : state) {
    const auto m = MatchBinary(s.orb_a, s.orb_b, {.mutual = true});
    n = m.size();
    benchmark::DoNotOptimize(m.data());
  }
  state.counters["rows"] = s.orb_a.rows;
  state.counters["matches"] = static_cast<double>(n);
}
BENCHMARK(BM_MatchBinary1000)->Unit(benchmark::kMillisecond);

// OpenCV's brute-force Hamming matcher (knn 2) on the same sets, for comparison.
void BM_CvBfMatcherHamming1000(benchmark::State& state) {
  cv::setNumThreads(1);
  const DescriptorSets& s = Sets();
  const cv::BFMatcher matcher(cv::NORM_HAMMING);
  for (auto _ : state) {
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(s.orb_a, s.orb_b, knn, 2);
    benchmark::DoNotOptimize(knn.data());
  }
}
BENCHMARK(BM_CvBfMatcherHamming1000)->Unit(benchmark::kMillisecond);

void BM_MatchBinaryGuided1000(benchmark::State& state) {
  const DescriptorSets& s = Sets();
  for (auto _ : state) {
    benchmark::DoNotOptimize(MatchBinaryGuided(s.orb_a, s.orb_b, s.uv_a, s.uv_b, 15.0).data());
  }
}
BENCHMARK(BM_MatchBinaryGuided1000)->Unit(benchmark::kMillisecond);

void BM_MatchFloat1000(benchmark::State& state) {
  const DescriptorSets& s = Sets();
  for (auto _ : state) benchmark::DoNotOptimize(MatchFloat(s.sift_a, s.sift_b).data());
  state.counters["rows"] = s.sift_a.rows;
}
BENCHMARK(BM_MatchFloat1000)->Unit(benchmark::kMillisecond);

// 300 corners through an exposure jump (x1.6, +20) at 752x480, with and without compensation.
void KltGainTrack(benchmark::State& state, bool compensate) {
  cv::setNumThreads(1);
  const cv::Mat& a = Texture(752, 480);
  cv::Mat b;
  testing::Shifted(a, 1.3, -0.7).convertTo(b, CV_8U, 1.6, 20.0);
  KltTrackerOptions options;
  options.gain_compensation = compensate;
  const KltTracker klt(options);
  const KltPyramid pa = klt.BuildPyramid(a);
  const KltPyramid pb = klt.BuildPyramid(b);
  std::vector<Eigen::Vector2d> points;
  for (const Corner& c : GridDetector({.max_features = 300, .border_px = 20}).Detect(a)) {
    points.push_back(c.uv_px);
  }
  int tracked = 0;
  for (auto _ : state) {
    const auto result = klt.Track(pa, pb, points);
    tracked = static_cast<int>(std::count_if(result.begin(), result.end(), [](const KltPoint& p) {
      return p.status == KltStatus::kTracked;
    }));
    benchmark::DoNotOptimize(result.data());
  }
  state.counters["points"] = static_cast<double>(points.size());
  state.counters["tracked"] = tracked;
}
void BM_KltGainCompensated300(benchmark::State& state) { KltGainTrack(state, true); }
void BM_KltUncompensated300(benchmark::State& state) { KltGainTrack(state, false); }
BENCHMARK(BM_KltGainCompensated300)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KltUncompensated300)->Unit(benchmark::kMillisecond);

void BM_Thumbnail(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat& image = Texture(752, 480);
  const cv::Mat other = MakeThumbnail(testing::Shifted(image, 5, 5), 100);
  for (auto _ : state) benchmark::DoNotOptimize(ThumbnailCost(MakeThumbnail(image, 100), other));
}
BENCHMARK(BM_Thumbnail)->Unit(benchmark::kMicrosecond);

// Three upright markers (60, 90 and 120 px across) pasted into a textured 640x480 image; Arg:
// libapriltag's quad_decimate x 10 (10: full resolution, 20: quads searched at half).
void BM_AprilTagDetect(benchmark::State& state) {
  cv::Mat image = Texture(640, 480).clone();
  const int sizes[3] = {60, 90, 120};
  for (int k = 0; k < 3; ++k) {
    cv::Mat tag;
    cv::resize(AprilTagImage(10 + k, 8, 2), tag, cv::Size(sizes[k] * 12 / 8, sizes[k] * 12 / 8), 0,
               0, cv::INTER_AREA);
    tag.copyTo(image(cv::Rect(40 + 200 * k, 150, tag.cols, tag.rows)));
  }
  AprilTagOptions options;
  options.quad_decimate = state.range(0) / 10.0;
  const AprilTagDetector detector(options);
  std::size_t found = 0;
  for (auto _ : state) {
    found = detector.Detect(image).size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["markers"] = static_cast<double>(found);
}
BENCHMARK(BM_AprilTagDetect)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mavis::features
