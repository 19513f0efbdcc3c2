// KltTracker: sub-pixel accuracy on known shifts, use of predictions, the forward–backward
// check against a corrupted track, the border check, and input checks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/features/grid_detector.h"
#include "mavis/features/klt_tracker.h"
#include "test_images.h"

namespace mavis::features {
namespace {

using ::testing::HasSubstr;
using testing::RandomTexture;
using testing::Shifted;
using ::testing::ThrowsMessage;
using testing::WaveTexture;

std::vector<Eigen::Vector2d> Corners(const cv::Mat& image, int border_px = 20) {
  GridDetectorOptions options;
  options.border_px = border_px;
  std::vector<Eigen::Vector2d> points;
  for (const Corner& c : GridDetector(options).Detect(image)) points.push_back(c.uv_px);
  return points;
}

TEST(KltTracker, TracksASubPixelShift) {
  const Eigen::Vector2d shift(2.3, -1.7);
  const cv::Mat a = WaveTexture(320, 240, /*seed=*/21);
  const cv::Mat b = WaveTexture(320, 240, /*seed=*/21, shift.x(), shift.y());
  const KltTracker klt;
  const std::vector<Eigen::Vector2d> points = Corners(a);
  ASSERT_GE(points.size(), 50u);
  const std::vector<KltPoint> tracked = klt.Track(klt.BuildPyramid(a), klt.BuildPyramid(b), points);
  ASSERT_EQ(tracked.size(), points.size());
  int good = 0;
  double sum2 = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(tracked[i].status, KltStatus::kTracked) << i;
    const double e = (tracked[i].uv_px - points[i] - shift).norm();
    sum2 += e * e;
    if (e < 0.05) ++good;
    EXPECT_LT(tracked[i].fb_error_px, 0.1);
  }
  EXPECT_LT(std::sqrt(sum2 / points.size()), 0.03);
  EXPECT_GE(good, 0.95 * points.size());
}

TEST(KltTracker, StartsAtThePrediction) {
  // 28 px is beyond a single-level 15 px window: without the prediction LK fails or lands
  // elsewhere; started 1 px off it converges.
  const Eigen::Vector2d shift(28.0, 0.0);
  const cv::Mat a = WaveTexture(320, 240, /*seed=*/22);
  const cv::Mat b = WaveTexture(320, 240, /*seed=*/22, shift.x(), shift.y());
  const KltTracker klt({.num_levels = 1});
  const std::vector<Eigen::Vector2d> points = Corners(a, 40);
  std::vector<Eigen::Vector2d> predicted;
  for (const Eigen::Vector2d& p : points) predicted.push_back(p + shift + Eigen::Vector2d(1, -1));
  const KltPyramid pa = klt.BuildPyramid(a);
  const KltPyramid pb = klt.BuildPyramid(b);
  const std::vector<KltPoint> plain = klt.Track(pa, pb, points);
  const std::vector<KltPoint> guided = klt.Track(pa, pb, points, predicted);
  int plain_right = 0, guided_right = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    auto right = [&](const KltPoint& p) {
      return p.status == KltStatus::kTracked && (p.uv_px - points[i] - shift).norm() < 0.1;
    };
    plain_right += right(plain[i]);
    guided_right += right(guided[i]);
  }
  EXPECT_LT(plain_right, 0.2 * points.size());
  EXPECT_GE(guided_right, 0.95 * points.size());
}

TEST(KltTracker, ForwardBackwardCheckRejectsACorruptedTrack) {
  const Eigen::Vector2d shift(1.5, 0.5);
  const cv::Mat a = WaveTexture(320, 240, /*seed=*/23);
  cv::Mat b = WaveTexture(320, 240, /*seed=*/23, shift.x(), shift.y());
  const std::vector<Eigen::Vector2d> points = {{80, 60}, {160, 120}, {240, 180}, {100, 170}};
  // Around the second point the new image shows unrelated texture (an occluder); it is
  // smooth and textured, so plain LK still "converges" somewhere.
  const cv::Mat other = WaveTexture(40, 40, /*seed=*/99);
  other.copyTo(b(cv::Rect(141, 101, 40, 40)));
  KltTrackerOptions options;
  options.num_levels = 2;
  const KltTracker checked(options);
  options.forward_backward_check = false;
  const KltTracker unchecked(options);
  const KltPyramid pa = checked.BuildPyramid(a);
  const KltPyramid pb = checked.BuildPyramid(b);
  const std::vector<KltPoint> with_fb = checked.Track(pa, pb, points);
  const std::vector<KltPoint> without_fb = unchecked.Track(pa, pb, points);
  for (size_t i : {0u, 2u, 3u}) {
    EXPECT_EQ(with_fb[i].status, KltStatus::kTracked) << i;
    EXPECT_LT((with_fb[i].uv_px - points[i] - shift).norm(), 0.05) << i;
  }
  EXPECT_NE(with_fb[1].status, KltStatus::kTracked)
      << "fb error " << with_fb[1].fb_error_px << " at " << with_fb[1].uv_px.transpose();
  EXPECT_GT(with_fb[1].fb_error_px, options.max_forward_backward_error_px);
  // Without the check the same track passes as tracked, at a wrong position.
  EXPECT_EQ(without_fb[1].status, KltStatus::kTracked);
  EXPECT_GT((without_fb[1].uv_px - points[1] - shift).norm(), 1.0);
}

TEST(KltTracker, ReportsPointsThatLeaveTheImage) {
  const cv::Mat a = RandomTexture(160, 120, /*seed=*/24);
  const cv::Mat b = Shifted(a, -3.0, 0.0);
  KltTrackerOptions options;
  options.border_px = 2.0;
  const KltTracker klt(options);
  // Lands at u = 1.0 (< border 2) and at u = 57.
  const std::vector<Eigen::Vector2d> points = {{4.0, 60.0}, {60.0, 60.0}};
  const std::vector<KltPoint> tracked = klt.Track(klt.BuildPyramid(a), klt.BuildPyramid(b), points);
  EXPECT_NE(tracked[0].status, KltStatus::kTracked);
  EXPECT_EQ(tracked[1].status, KltStatus::kTracked);
  EXPECT_EQ(ToString(KltStatus::kOutOfImage), "out_of_image");
}

TEST(KltTracker, FlatImageLosesEveryPoint) {
  const cv::Mat flat(120, 160, CV_8UC1, cv::Scalar(90));
  const KltTracker klt;
  const KltPyramid p = klt.BuildPyramid(flat);
  const std::vector<Eigen::Vector2d> points = {{50, 50}, {80, 60}};
  for (const KltPoint& t : klt.Track(p, p, points)) EXPECT_EQ(t.status, KltStatus::kNotFound);
  EXPECT_TRUE(klt.Track(p, p, {}).empty());
}

TEST(KltTracker, BuildsThePyramidItNeeds) {
  const KltTracker klt({.num_levels = 4});
  const KltPyramid p = klt.BuildPyramid(cv::Mat(240, 320, CV_8UC1, cv::Scalar(1)));
  EXPECT_EQ(p.num_levels(), 4);
  EXPECT_EQ(p.size(), cv::Size(320, 240));
  EXPECT_EQ(p.levels().size(), 8u);  // image and gradients per level
}

TEST(KltTracker, RejectsBadInput) {
  EXPECT_THAT([] { KltTracker({.window_size_px = 14}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("window_size_px = 14, must be odd")));
  EXPECT_THAT([] { KltTracker({.num_levels = 0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("num_levels = 0")));
  const KltTracker klt;
  EXPECT_THAT([&] { klt.BuildPyramid(cv::Mat(10, 10, CV_8UC3)); },
              ThrowsMessage<std::logic_error>(HasSubstr("8-bit grey")));
  const KltPyramid small = klt.BuildPyramid(cv::Mat(60, 80, CV_8UC1, cv::Scalar(1)));
  const KltPyramid large = klt.BuildPyramid(cv::Mat(120, 160, CV_8UC1, cv::Scalar(1)));
  const std::vector<Eigen::Vector2d> points = {{10, 10}};
  EXPECT_THAT([&] { klt.Track(small, large, points); },
              ThrowsMessage<std::logic_error>(HasSubstr("different image sizes")));
  const std::vector<Eigen::Vector2d> two = {{1, 1}, {2, 2}};
  EXPECT_THAT([&] { klt.Track(small, small, points, two); },
              ThrowsMessage<std::logic_error>(HasSubstr("2 predictions for 1 points")));
}

}  // namespace
}  // namespace mavis::features
