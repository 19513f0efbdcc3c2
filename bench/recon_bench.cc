#include <filesystem>

#include <benchmark/benchmark.h>

#include "mavis/base/rng.h"
#include "mavis/pipelines/recon_run.h"
#include "mavis/recon/incremental_sfm.h"
#include "mavis/recon/pair_matching.h"
#include "synthetic_scene.h"

namespace {

cv::Mat RandomDescriptors(mavis::Rng& rng, int n) {
  cv::Mat d(n, 128, CV_32F);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 128; ++k) d.at<float>(i, k) = static_cast<float>(std::abs(rng.Gaussian()));
    d.row(i) /= cv::norm(d.row(i));
  }
  return d;
}

void BM_MatchDescriptors(benchmark::State& state) {
  mavis::Rng rng(1);
  const int n = static_cast<int>(state.range(0));
  const cv::Mat a = RandomDescriptors(rng, n), b = RandomDescriptors(rng, n);
  for (auto _ : state) benchmark::DoNotOptimize(mavis::recon::MatchDescriptors(a, b, {}));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MatchDescriptors)->Arg(1000)->Arg(2000)->Arg(4000)->Unit(benchmark::kMillisecond);

void BM_IncrementalSfm(benchmark::State& state) {
  mavis::recon::testing::SyntheticSceneOptions so;
  so.num_images = static_cast<int>(state.range(0));
  so.num_points = 1000;
  so.arc_deg = 180.0;
  const auto scene = mavis::recon::testing::MakeSyntheticScene(so);
  for (auto _ : state) {
    const auto result = mavis::recon::RunIncrementalSfm(scene.problem, {});
    state.counters["registered"] = result.report.num_registered;
    state.counters["ba_s"] = result.report.timings.bundle_adjustment_s;
  }
}
BENCHMARK(BM_IncrementalSfm)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond);

// The whole sparse pipeline (features, exhaustive matching, SfM) on 16 real 640x480 views; the
// per-stage seconds are counters.
void BM_ReconTempleSparseRing(benchmark::State& state) {
  const std::filesystem::path dir = std::filesystem::path(MAVIS_SOURCE_DIR) / ".." / "shared" /
                                    "data" / "middlebury_templeSparseRing";
  if (!std::filesystem::exists(dir)) {
    state.SkipWithError("no templeSparseRing in ../shared/data");
    return;
  }
  mavis::pipelines::ReconRunOptions options;
  options.dense = false;
  for (auto _ : state) {
    const auto result = mavis::pipelines::RunRecon(dir, options);
    for (const auto& t : result.timings) state.counters[t.stage + "_s"] = t.seconds;
    state.counters["registered"] = result.sfm.num_registered;
  }
}
BENCHMARK(BM_ReconTempleSparseRing)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
