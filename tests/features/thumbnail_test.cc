// Thumbnails: size and zero mean, invariance to brightness gain and offset, and retrieval of
// the right view among 20 of one scene; input checks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/features/thumbnail.h"
#include "test_images.h"

namespace mavis::features {
namespace {

using ::testing::HasSubstr;
using testing::MultiScaleTexture;
using ::testing::ThrowsMessage;

TEST(Thumbnail, IsSmallZeroMeanAndBrightnessInvariant) {
  const cv::Mat image = MultiScaleTexture(640, 480, /*seed=*/81);
  const cv::Mat t = MakeThumbnail(image, 100);
  EXPECT_EQ(t.cols, 100);
  EXPECT_EQ(t.rows, 75);
  EXPECT_EQ(t.type(), CV_32FC1);
  EXPECT_NEAR(cv::mean(t)[0], 0.0, 1e-4);
  cv::Mat brighter;
  image.convertTo(brighter, CV_8U, 0.8, 30.0);
  EXPECT_LT(ThumbnailCost(t, MakeThumbnail(brighter, 100)), 0.01);
  // Without contrast normalisation an offset is still free, a gain is not.
  ThumbnailOptions raw;
  raw.normalize_contrast = false;
  cv::Mat offset;
  image.convertTo(offset, CV_8U, 1.0, 25.0);
  const cv::Mat r = MakeThumbnail(image, raw);
  EXPECT_LT(ThumbnailCost(r, MakeThumbnail(offset, raw)), 1.0);  // grey levels^2
  EXPECT_GT(ThumbnailCost(r, MakeThumbnail(brighter, raw)), 10.0);
}

TEST(Thumbnail, FindsTheRightViewAmongTwenty) {
  // 20 views (320x240 crops) of one 1200x900 scene on a 5x4 grid, 160 px apart (half
  // overlapping); each query is its view moved by a few pixels, re-exposed and noisy.
  const cv::Mat scene = MultiScaleTexture(1200, 900, /*seed=*/82);
  std::vector<cv::Point> corners;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 5; ++c) corners.emplace_back(100 + 180 * c, 100 + 160 * r);
  }
  std::vector<cv::Mat> keyframes;
  for (const cv::Point& p : corners)
    keyframes.push_back(MakeThumbnail(scene(cv::Rect(p, cv::Size(320, 240))), 100));
  Rng rng(83);
  int correct = 0;
  double worst_margin = 1e9;
  for (size_t k = 0; k < corners.size(); ++k) {
    const cv::Point moved = corners[k] + cv::Point(static_cast<int>(rng.UniformInt(-8, 8)),
                                                   static_cast<int>(rng.UniformInt(-8, 8)));
    cv::Mat query;
    scene(cv::Rect(moved, cv::Size(320, 240))).convertTo(query, CV_32F, 1.3, -15.0);
    for (int v = 0; v < query.rows; ++v) {
      for (int u = 0; u < query.cols; ++u)
        query.at<float>(v, u) += static_cast<float>(rng.Gaussian(0.0, 6.0));
    }
    query.convertTo(query, CV_8U);
    const cv::Mat q = MakeThumbnail(query, 100);
    std::vector<double> cost;
    for (const cv::Mat& t : keyframes) cost.push_back(ThumbnailCost(q, t));
    const size_t best = std::min_element(cost.begin(), cost.end()) - cost.begin();
    correct += best == k;
    double second = 1e9;
    for (size_t j = 0; j < cost.size(); ++j) {
      if (j != k) second = std::min(second, cost[j]);
    }
    worst_margin = std::min(worst_margin, second - cost[k]);
  }
  std::printf("thumbnail retrieval: %d of 20, worst margin %.3f\n", correct, worst_margin);
  EXPECT_EQ(correct, 20);
  EXPECT_GT(worst_margin, 0.2);
}

TEST(Thumbnail, RejectsBadInput) {
  EXPECT_THAT([] { MakeThumbnail(cv::Mat(), 100); },
              ThrowsMessage<std::logic_error>(HasSubstr("non-empty")));
  const cv::Mat colour(48, 64, CV_8UC3);
  EXPECT_THAT([&] { MakeThumbnail(colour, 100); },
              ThrowsMessage<std::logic_error>(HasSubstr("8-bit grey")));
  const cv::Mat grey(48, 64, CV_8UC1, cv::Scalar(7));
  EXPECT_THAT([&] { MakeThumbnail(grey, 2); },
              ThrowsMessage<InvalidOptions>(HasSubstr("width_px")));
  EXPECT_THAT([&] { ThumbnailCost(MakeThumbnail(grey, 32), MakeThumbnail(grey, 16)); },
              ThrowsMessage<std::logic_error>(HasSubstr("of one size")));
  EXPECT_EQ(cv::countNonZero(MakeThumbnail(grey, 32)), 0);  // flat stays flat
}

}  // namespace
}  // namespace mavis::features
