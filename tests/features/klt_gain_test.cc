// KltTracker gain compensation: an exposure jump (x1.6, +20 grey levels, with saturation) between
// two frames of a moving view is tracked with the option and measurably worse without it; the
// estimated gain and bias; the default stays off and leaves results unchanged.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/features/feature_tracker.h"
#include "mavis/features/grid_detector.h"
#include "mavis/features/klt_tracker.h"
#include "test_images.h"

namespace mavis::features {
namespace {

using testing::WaveTexture;

cv::Mat Exposed(const cv::Mat& image, double gain, double bias) {
  cv::Mat out;
  image.convertTo(out, CV_8U, gain, bias);  // saturates at 255, as a sensor does
  return out;
}

struct Outcome {
  int tracked = 0;
  int accurate = 0;  // tracked within 0.1 px of the truth
  double rms_px = 0.0;
  KltGain gain;
};

// A dim view (grey levels ~5-150, so that x1.6 + 20 saturates few pixels) moved by a sub-pixel
// shift, re-exposed; `bright` uses the full-range view instead, where x1.6 + 20 saturates about
// a third of the pixels.
Outcome TrackJump(bool compensate, double gain, double bias, bool bright = false) {
  const Eigen::Vector2d shift(1.6, -0.9);
  const double dim = bright ? 1.0 : 0.55, dim_offset = bright ? 0.0 : 5.0;
  const cv::Mat a = Exposed(WaveTexture(320, 240, /*seed=*/41), dim, dim_offset);
  const cv::Mat b =
      Exposed(Exposed(WaveTexture(320, 240, /*seed=*/41, shift.x(), shift.y()), dim, dim_offset),
              gain, bias);
  KltTrackerOptions options;
  options.gain_compensation = compensate;
  const KltTracker klt(options);
  GridDetectorOptions detector;
  detector.border_px = 20;
  std::vector<Eigen::Vector2d> points;
  for (const Corner& c : GridDetector(detector).Detect(a)) points.push_back(c.uv_px);
  Outcome out;
  const std::vector<KltPoint> tracked =
      klt.Track(klt.BuildPyramid(a), klt.BuildPyramid(b), points, {}, &out.gain);
  double sum2 = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (tracked[i].status != KltStatus::kTracked) continue;
    const double e = (tracked[i].uv_px - points[i] - shift).norm();
    ++out.tracked;
    out.accurate += e < 0.1 ? 1 : 0;
    sum2 += e * e;
  }
  out.rms_px = out.tracked > 0 ? std::sqrt(sum2 / out.tracked) : 0.0;
  EXPECT_GE(points.size(), 100u);
  return out;
}

TEST(KltGain, ExposureJumpIsTrackedWithCompensationAndWorseWithout) {
  const Outcome without = TrackJump(false, 1.6, 20.0);
  const Outcome with = TrackJump(true, 1.6, 20.0);
  const Outcome reference = TrackJump(false, 1.0, 0.0);  // no exposure change
  RecordProperty("accurate_without", without.accurate);
  RecordProperty("accurate_with", with.accurate);
  std::printf(
      "exposure x1.6 +20: without %d tracked, %d within 0.1 px, rms %.3f px; with %d, %d, "
      "%.3f px (gain %.4f bias %.2f); no change: %d, %d, %.3f px\n",
      without.tracked, without.accurate, without.rms_px, with.tracked, with.accurate, with.rms_px,
      with.gain.gain, with.gain.bias, reference.tracked, reference.accurate, reference.rms_px);
  EXPECT_NEAR(with.gain.gain, 1.6, 0.02);
  EXPECT_NEAR(with.gain.bias, 20.0, 2.0);
  EXPECT_TRUE(with.gain.refined);
  EXPECT_EQ(without.gain.num_samples, 0);  // not estimated when off
  EXPECT_GE(with.accurate, 0.9 * reference.accurate);
  EXPECT_LT(with.rms_px, 0.05);
  EXPECT_GE(with.accurate, without.accurate + 0.5 * reference.accurate);
}

TEST(KltGain, SaturatingExposureJumpStillGivesTheRightGain) {
  // Saturated windows cannot be tracked exactly by any brightness model; the estimate must not
  // be biased by them, and the unsaturated windows must come back.
  const Outcome without = TrackJump(false, 1.6, 20.0, /*bright=*/true);
  const Outcome with = TrackJump(true, 1.6, 20.0, /*bright=*/true);
  std::printf(
      "saturating x1.6 +20: without %d tracked, %d within 0.1 px, rms %.3f px; with %d, "
      "%d, %.3f px (gain %.4f bias %.2f)\n",
      without.tracked, without.accurate, without.rms_px, with.tracked, with.accurate, with.rms_px,
      with.gain.gain, with.gain.bias);
  EXPECT_NEAR(with.gain.gain, 1.6, 0.02);
  EXPECT_NEAR(with.gain.bias, 20.0, 2.0);
  EXPECT_GE(with.accurate, without.accurate + 30);
}

TEST(KltGain, EstimatesGainAndBiasFromQuantilesOfAStaticView) {
  const cv::Mat a = WaveTexture(320, 240, /*seed=*/42);
  const KltTracker klt({.gain_compensation = true});
  for (const auto& [gain, bias] : {std::pair{1.6, 20.0}, {0.7, -5.0}, {1.0, 30.0}}) {
    const KltGain g = klt.EstimateGainFromQuantiles(a, Exposed(a, gain, bias));
    EXPECT_NEAR(g.gain, gain, 0.02) << gain << " " << bias;
    EXPECT_NEAR(g.bias, bias, 2.0) << gain << " " << bias;
    EXPECT_GT(g.num_samples, 10);
  }
}

TEST(KltGain, NoChangeGivesTheIdentityAndSameTracks) {
  const cv::Mat a = WaveTexture(320, 240, /*seed=*/43);
  const cv::Mat b = WaveTexture(320, 240, /*seed=*/43, 0.8, 0.4);
  std::vector<Eigen::Vector2d> points;
  for (const Corner& c : GridDetector({.border_px = 20}).Detect(a)) points.push_back(c.uv_px);
  const KltTracker plain;
  const KltTracker compensating({.gain_compensation = true});
  KltGain g;
  const auto p = plain.Track(plain.BuildPyramid(a), plain.BuildPyramid(b), points);
  const auto c = compensating.Track(compensating.BuildPyramid(a), compensating.BuildPyramid(b),
                                    points, {}, &g);
  EXPECT_NEAR(g.gain, 1.0, 0.01);
  EXPECT_NEAR(g.bias, 0.0, 1.0);
  int same = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    same += (p[i].status == c[i].status && (p[i].uv_px - c[i].uv_px).norm() < 0.02) ? 1 : 0;
  }
  EXPECT_GE(same, 0.95 * points.size());
}

// A FeatureTracker run whose exposure jumps at frame 5: with compensation the tracks live on.
int SurvivorsOfJump(bool compensate, double* gain_at_jump) {
  FeatureTrackerOptions options;
  options.klt.gain_compensation = compensate;
  options.detector.border_px = 20;
  FeatureTracker tracker(options);
  size_t before = 0;
  for (int k = 0; k < 8; ++k) {
    const double exposure = k >= 5 ? 1.6 : 1.0, offset = k >= 5 ? 20.0 : 0.0;
    const cv::Mat image =
        Exposed(WaveTexture(320, 240, /*seed=*/44, 0.7 * k, -0.4 * k), exposure, offset);
    tracker.Process(image);
    if (k == 4) before = tracker.tracks().size();
    if (k == 5) {
      *gain_at_jump = tracker.last_stats().gain.gain;
      return tracker.last_stats().num_tracked * 100 / static_cast<int>(before);
    }
  }
  return 0;
}

TEST(KltGain, FeatureTrackerKeepsItsTracksThroughAnExposureJump) {
  double gain_with = 0.0, gain_without = 0.0;
  const int with = SurvivorsOfJump(true, &gain_with);
  const int without = SurvivorsOfJump(false, &gain_without);
  std::printf("tracks surviving the jump: %d %% with, %d %% without compensation\n", with, without);
  EXPECT_NEAR(gain_with, 1.6, 0.03);
  EXPECT_EQ(gain_without, 1.0);
  EXPECT_GE(with, 85);
  EXPECT_GT(with, without + 15);
}

}  // namespace
}  // namespace mavis::features
