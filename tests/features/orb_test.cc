// ORB: descriptors at given points survive a known rotation (and, at the matching scale, a
// scale change); detect-and-describe matches a rotated and scaled copy; the border flags; the
// intensity-centroid angle turns with the image; input checks.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/features/grid_detector.h"
#include "mavis/features/matcher.h"
#include "mavis/features/orb.h"
#include "test_images.h"

namespace mavis::features {
namespace {

using testing::Apply;
using ::testing::HasSubstr;
using testing::MultiScaleTexture;
using testing::SimilarityAboutCentre;
using ::testing::ThrowsMessage;
using testing::Warped;

double AngleDiff(double a, double b) { return std::remainder(a - b, 2.0 * CV_PI); }

std::vector<Eigen::Vector2d> FastCorners(const cv::Mat& image, int n) {
  GridDetectorOptions options;
  options.method = CornerMethod::kFast;
  options.max_features = n;
  options.border_px = 60;
  std::vector<Eigen::Vector2d> uv;
  for (const Corner& c : GridDetector(options).Detect(image)) uv.push_back(c.uv_px);
  return uv;
}

// Fraction of points whose best match among all described points of the other image is its own
// warped copy.
// b is a turned by angle_rad and reduced by `reduction` (>= 1): a's points are described at
// that scale, b's at full resolution.
double RecallAtGivenPoints(double angle_rad, double reduction) {
  const cv::Mat a = MultiScaleTexture(480, 400, /*seed=*/51);
  const cv::Mat M = SimilarityAboutCentre(a.size(), angle_rad, 1.0 / reduction);
  const cv::Mat b = Warped(a, M);
  const std::vector<Eigen::Vector2d> uv_a = FastCorners(a, 400);
  std::vector<Eigen::Vector2d> uv_b;
  for (const Eigen::Vector2d& p : uv_a) uv_b.push_back(Apply(M, p));
  const OrbDescriptors da = ComputeOrbDescriptors(a, uv_a, {.scale = reduction});
  const OrbDescriptors db = ComputeOrbDescriptors(b, uv_b);
  int correct = 0, total = 0, turned = 0;
  for (size_t i = 0; i < uv_a.size(); ++i) {
    if (!da.valid[i] || !db.valid[i]) continue;
    ++total;
    turned += std::abs(AngleDiff(AngleDiff(db.angle_rad[i], da.angle_rad[i]), angle_rad)) < 0.2;
  }
  // The centroid angle is unstable only where the disc is nearly symmetric.
  EXPECT_GT(turned, 0.9 * total);
  const std::vector<Match> matches =
      MatchBinary(da.descriptors, db.descriptors, {.max_ratio = 1.0}, da.valid, db.valid);
  for (const Match& m : matches) correct += m.query == m.train ? 1 : 0;
  EXPECT_GE(total, 120);
  return static_cast<double>(correct) / total;
}

TEST(Orb, DescriptorsAtGivenPointsAreRotationInvariant) {
  for (const double angle_deg : {0.0, 30.0, 90.0, -135.0}) {
    const double recall = RecallAtGivenPoints(angle_deg * CV_PI / 180.0, 1.0);
    EXPECT_GT(recall, 0.9) << angle_deg << " deg";
  }
}

TEST(Orb, DescriptorsAtTheMatchingScaleSurviveAScaleChange) {
  EXPECT_GT(RecallAtGivenPoints(20.0 * CV_PI / 180.0, 1.5), 0.85);
}

TEST(Orb, PointsNearTheBorderAreInvalid) {
  const cv::Mat a = MultiScaleTexture(200, 160, /*seed=*/52);
  const std::vector<Eigen::Vector2d> uv = {
      {100, 80}, {kOrbBorderPx, 80}, {kOrbBorderPx - 1, 80}, {100, 160 - kOrbBorderPx},
      {-5, 3},   {std::nan(""), 50}};
  const OrbDescriptors d = ComputeOrbDescriptors(a, uv);
  EXPECT_EQ(d.descriptors.rows, 6);
  EXPECT_EQ(d.descriptors.cols, kOrbDescriptorBytes);
  EXPECT_EQ(d.valid, (std::vector<std::uint8_t>{1, 1, 0, 0, 0, 0}));
  EXPECT_EQ(cv::countNonZero(d.descriptors.row(2)), 0);
  EXPECT_EQ(d.num_valid(), 2);
}

TEST(Orb, DetectAndDescribeMatchesARotatedScaledCopy) {
  const cv::Mat a = MultiScaleTexture(640, 480, /*seed=*/53);
  const cv::Mat M = SimilarityAboutCentre(a.size(), 35.0 * CV_PI / 180.0, 1.3);
  const cv::Mat b = Warped(a, M);
  const OrbFeatures fa = DetectAndDescribeOrb(a, {.max_features = 1000});
  const OrbFeatures fb = DetectAndDescribeOrb(b, {.max_features = 1000});
  ASSERT_GE(fa.keypoints.size(), 800u);
  ASSERT_EQ(fa.descriptors.rows, static_cast<int>(fa.keypoints.size()));
  int levels_used = 0;
  for (int l = 0; l < 8; ++l) {
    levels_used += std::any_of(fa.keypoints.begin(), fa.keypoints.end(),
                               [&](const OrbKeypoint& k) { return k.level == l; });
  }
  EXPECT_GE(levels_used, 6);
  const std::vector<Match> matches =
      MatchBinary(fa.descriptors, fb.descriptors, {.max_ratio = 0.75, .mutual = true});
  int correct = 0;
  for (const Match& m : matches) {
    const Eigen::Vector2d predicted = Apply(M, fa.keypoints[m.query].uv_px);
    correct += (predicted - fb.keypoints[m.train].uv_px).norm() < 3.0 * fa.keypoints[m.query].scale;
  }
  std::printf("ORB 35 deg x1.3: %zu matches, %d consistent with the warp\n", matches.size(),
              correct);
  EXPECT_GE(matches.size(), 120u);
  EXPECT_GT(correct, 0.9 * matches.size());
}

TEST(Orb, DetectAndDescribeRespectsTheMaskAndIsDeterministic) {
  const cv::Mat a = MultiScaleTexture(320, 240, /*seed=*/54);
  cv::Mat mask(a.size(), CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 0, 320, 120)).setTo(0);
  const OrbFeatures f = DetectAndDescribeOrb(a, {.max_features = 300}, mask);
  ASSERT_GE(f.keypoints.size(), 50u);
  for (const OrbKeypoint& k : f.keypoints) EXPECT_GE(k.uv_px.y(), 119.0 - k.scale) << k.level;
  const OrbFeatures g = DetectAndDescribeOrb(a, {.max_features = 300}, mask);
  ASSERT_EQ(f.keypoints.size(), g.keypoints.size());
  EXPECT_EQ(cv::norm(f.descriptors, g.descriptors, cv::NORM_HAMMING), 0.0);
}

TEST(Orb, RejectsBadInput) {
  const std::vector<Eigen::Vector2d> uv = {{50, 50}};
  EXPECT_THAT([&] { ComputeOrbDescriptors(cv::Mat(), uv); },
              ThrowsMessage<std::logic_error>(HasSubstr("non-empty")));
  const cv::Mat colour(100, 100, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_THAT([&] { ComputeOrbDescriptors(colour, uv); },
              ThrowsMessage<std::logic_error>(HasSubstr("8-bit grey")));
  EXPECT_THAT([&] { DetectAndDescribeOrb(colour); },
              ThrowsMessage<std::logic_error>(HasSubstr("8-bit grey")));
  const cv::Mat grey(100, 100, CV_8UC1, cv::Scalar(1));
  EXPECT_THAT([&] { ComputeOrbDescriptors(grey, uv, {.scale = 0.5}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("scale")));
  EXPECT_THAT([&] { DetectAndDescribeOrb(grey, {.scale_factor = 1.0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("scale_factor")));
}

}  // namespace
}  // namespace mavis::features
