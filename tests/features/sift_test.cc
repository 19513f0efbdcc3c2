// SIFT: matches between a rotated, scaled copy agree with the warp (plain and RootSIFT);
// descriptors are unit rows; max_features and the mask are honoured; input checks.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/features/matcher.h"
#include "mavis/features/sift.h"
#include "test_images.h"

namespace mavis::features {
namespace {

using testing::Apply;
using ::testing::HasSubstr;
using testing::MultiScaleTexture;
using testing::SimilarityAboutCentre;
using ::testing::ThrowsMessage;
using testing::Warped;

TEST(Sift, MatchesOfARotatedScaledCopyFollowTheWarp) {
  const cv::Mat a = MultiScaleTexture(480, 360, /*seed=*/61);
  const cv::Mat M = SimilarityAboutCentre(a.size(), 40.0 * CV_PI / 180.0, 1.4);
  const cv::Mat b = Warped(a, M);
  for (const bool root : {false, true}) {
    const SiftOptions options{.max_features = 800, .root_sift = root};
    const SiftFeatures fa = DetectSift(a, options);
    const SiftFeatures fb = DetectSift(b, options);
    ASSERT_GE(fa.keypoints.size(), 300u);
    ASSERT_EQ(fa.descriptors.rows, static_cast<int>(fa.keypoints.size()));
    ASSERT_EQ(fa.descriptors.cols, kSiftDescriptorSize);
    for (int i = 0; i < fa.descriptors.rows; ++i) {
      ASSERT_NEAR(cv::norm(fa.descriptors.row(i)), 1.0, 1e-4);
    }
    const std::vector<Match> matches =
        MatchFloat(fa.descriptors, fb.descriptors, {.max_ratio = 0.8});
    int correct = 0;
    for (const Match& m : matches) {
      correct += (Apply(M, fa.keypoints[m.query].uv_px) - fb.keypoints[m.train].uv_px).norm() < 3.0;
    }
    std::printf("SIFT%s 40 deg x1.4: %zu matches, %d consistent with the warp\n",
                root ? " (RootSIFT)" : "", matches.size(), correct);
    EXPECT_GE(matches.size(), 150u) << root;
    EXPECT_GT(correct, 0.9 * matches.size()) << root;
  }
}

TEST(Sift, KeepsTheStrongestAndHonoursTheMask) {
  const cv::Mat a = MultiScaleTexture(320, 240, /*seed=*/62);
  const SiftFeatures all = DetectSift(a, {.max_features = 0});
  const SiftFeatures few = DetectSift(a, {.max_features = 50});
  ASSERT_GT(all.keypoints.size(), 100u);
  ASSERT_EQ(few.keypoints.size(), 50u);
  for (size_t i = 0; i < few.keypoints.size(); ++i) {
    EXPECT_EQ(few.keypoints[i].uv_px, all.keypoints[i].uv_px);
    if (i > 0) {
      EXPECT_LE(few.keypoints[i].response, few.keypoints[i - 1].response);
    }
  }
  cv::Mat mask(a.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(160, 0, 160, 240)).setTo(255);
  const SiftFeatures right = DetectSift(a, {}, mask);
  ASSERT_GT(right.keypoints.size(), 20u);
  for (const SiftKeypoint& k : right.keypoints) EXPECT_GE(k.uv_px.x(), 159.0);
}

TEST(Sift, RejectsBadInput) {
  EXPECT_THAT([] { DetectSift(cv::Mat()); },
              ThrowsMessage<std::logic_error>(HasSubstr("non-empty")));
  const cv::Mat f(50, 50, CV_32F, cv::Scalar(0));
  EXPECT_THAT([&] { DetectSift(f); }, ThrowsMessage<std::logic_error>(HasSubstr("8-bit grey")));
  const cv::Mat grey(50, 50, CV_8UC1, cv::Scalar(0));
  EXPECT_THAT([&] { DetectSift(grey, {.contrast_threshold = 0.0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("contrast_threshold")));
  EXPECT_TRUE(DetectSift(grey).keypoints.empty());  // flat: nothing, no crash
}

}  // namespace
}  // namespace mavis::features
