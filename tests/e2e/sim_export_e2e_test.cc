// `mavis sim` end to end: 4 s of the shipped room_circle scenario exported, checked as a
// dataset, and its cam0 frames tracked with the features KLT tracker. Long tracks say the images
// are what a visual front end needs: textured, sharp and consistent from frame to frame.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/features/feature_tracker.h"
#include "mavis/io/euroc_check.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/pipelines/sim_export.h"
#include "mavis/sim/scenario.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;

double Median(std::vector<int> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t mid = values.size() / 2;
  return values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

// Track lives (frames a track was seen in) of the features FeatureTracker (KLT with a
// forward-backward check; grid detector topping up to 150 tracks) over a sequence.
struct TrackStats {
  // The features a frame holds: over every frame at least `horizon` frames from either end,
  // the life of each of its tracks (what a VO front end sees in a typical frame).
  double median_life_in_view = 0.0;
  double median_life_first_frame = 0.0;  // the tracks detected in the first frame
  // Every track born at least `horizon` frames before the end. Dominated by corners that the
  // detector refills in poor cells every frame and that die within a few frames.
  double median_life_all = 0.0;
  int num_tracks = 0;
  double mean_alive = 0.0;  // tracks per frame
};

TrackStats TrackFrames(const io::EurocCameraStream& camera, int horizon) {
  features::FeatureTracker tracker;
  struct Seen {
    int born = 0;
    int last = 0;
  };
  std::map<features::TrackId, Seen> seen;
  std::vector<std::vector<features::TrackId>> in_frame;
  const int n = static_cast<int>(camera.frames.size());
  for (int f = 0; f < n; ++f) {
    in_frame.emplace_back();
    for (const features::FeatureTrack& track :
         tracker.Process(camera.LoadImage(static_cast<std::size_t>(f)))) {
      auto [it, inserted] = seen.try_emplace(track.id, Seen{f, f});
      it->second.last = f;
      in_frame.back().push_back(track.id);
    }
  }
  auto life = [&](features::TrackId id) { return seen[id].last - seen[id].born + 1; };
  std::vector<int> in_view, first, all;
  std::size_t alive = 0;
  for (int f = 0; f < n; ++f) {
    alive += in_frame[f].size();
    for (const features::TrackId id : in_frame[f]) {
      if (f >= horizon && f < n - horizon) in_view.push_back(life(id));
      if (f == 0) first.push_back(life(id));
    }
  }
  for (const auto& [id, s] : seen) {
    if (s.born < n - horizon) all.push_back(s.last - s.born + 1);
  }
  return {.median_life_in_view = Median(in_view),
          .median_life_first_frame = Median(first),
          .median_life_all = Median(all),
          .num_tracks = static_cast<int>(seen.size()),
          .mean_alive = n > 0 ? static_cast<double>(alive) / n : 0.0};
}

TEST(SimExportE2e, RoomCircleExportsACleanDatasetWithLongKltTracks) {
  const fs::path scenario_path = "scenarios/room_circle.yaml";
  if (!fs::exists(scenario_path)) GTEST_SKIP() << "no scenario at " << scenario_path;
  sim::Scenario scenario = sim::LoadScenarioYaml(scenario_path);
  scenario.duration_ns = FromSeconds(4.0);
  const fs::path out = testing::TestTempDir() / "room_circle";
  fs::remove_all(out);
  SimExportSummary summary;
  try {
    summary = ExportScenario(scenario, out);
  } catch (const InvalidOptions&) {
    throw;
  } catch (const InputError&) {
    throw;
  } catch (const UserError& e) {
    GTEST_SKIP() << "no OpenGL rendering on this machine: " << e.what();
  }
  std::cout << "exported " << summary.simulated_s << " s: " << summary.num_images << " images, "
            << summary.num_samples << " samples, " << summary.megabytes() << " MB in "
            << summary.wall_time_s << " s (" << summary.megabytes_per_s() << " MB/s)\n";

  const io::EurocCheckReport report = io::CheckEurocDataset(out);
  EXPECT_TRUE(report.usable()) << report.Summary();
  for (const io::DatasetIssue& issue : report.issues) std::cout << issue.ToString() << '\n';
  EXPECT_EQ(report.num_warnings, 0) << report.Summary();

  const io::EurocDataset dataset = io::ReadEurocDataset(out / "mav0");
  const io::EurocCameraStream* cam0 = dataset.FindCamera("cam0");
  ASSERT_NE(cam0, nullptr);
  const double expected_frames = 4.0 * cam0->calibration.rate_hz;
  EXPECT_NEAR(static_cast<double>(cam0->frames.size()), expected_frames, 1.0);
  ASSERT_FALSE(dataset.imus.empty());
  ASSERT_FALSE(dataset.ground_truths.empty());

  const TrackStats stats = TrackFrames(*cam0, /*horizon=*/20);
  std::cout << "KLT over cam0 (" << cam0->frames.size() << " frames at "
            << cam0->calibration.rate_hz << " Hz): " << stats.num_tracks << " tracks, "
            << stats.mean_alive << " per frame; median life of the tracks in view "
            << stats.median_life_in_view << " frames, of the first frame's "
            << stats.median_life_first_frame << ", of all tracks " << stats.median_life_all << "\n";
  RecordProperty("median_track_life_in_view_frames", std::to_string(stats.median_life_in_view));
  RecordProperty("median_track_life_first_frame", std::to_string(stats.median_life_first_frame));
  EXPECT_GT(stats.mean_alive, 120.0);
  // Measured 28 and 31 frames (1.4 and 1.55 s at 20 Hz) on 4 s of room_circle.
  EXPECT_GE(stats.median_life_in_view, 15.0);
  EXPECT_GE(stats.median_life_first_frame, 15.0);
}

}  // namespace
}  // namespace mavis::pipelines
