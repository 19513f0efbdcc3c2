// ImagePyramid: level sizes, low-pass content, coordinate scales and input checks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/features/image_pyramid.h"

namespace mavis::features {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

cv::Mat Checkerboard(int width, int height) {
  cv::Mat image(height, width, CV_8UC1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) image.at<unsigned char>(v, u) = ((u + v) % 2) ? 255 : 0;
  }
  return image;
}

TEST(ImagePyramid, HalvesEachLevelRoundingUp) {
  const ImagePyramid euroc(cv::Mat(480, 752, CV_8UC1, cv::Scalar(7)), {});
  ASSERT_EQ(euroc.num_levels(), 4);
  EXPECT_EQ(euroc.level(1).size(), cv::Size(376, 240));
  EXPECT_EQ(euroc.level(2).size(), cv::Size(188, 120));
  EXPECT_EQ(euroc.level(3).size(), cv::Size(94, 60));

  ImagePyramidOptions options;
  options.num_levels = 10;
  options.min_size_px = 10;
  const ImagePyramid odd(cv::Mat(75, 101, CV_8UC1, cv::Scalar(7)), options);
  // 101x75 -> 51x38 -> 26x19 -> 13x10; the next (7x5) is below 10 px.
  ASSERT_EQ(odd.num_levels(), 4);
  EXPECT_EQ(odd.level(1).size(), cv::Size(51, 38));
  EXPECT_EQ(odd.level(2).size(), cv::Size(26, 19));
  EXPECT_EQ(odd.level(3).size(), cv::Size(13, 10));
  for (int l = 0; l < odd.num_levels(); ++l) {
    EXPECT_EQ(odd.level(l).type(), CV_8UC1);
    EXPECT_EQ(cv::countNonZero(odd.level(l) != 7), 0) << "a flat image stays flat, level " << l;
  }
}

TEST(ImagePyramid, SmallInputsKeepLevelZero) {
  ImagePyramidOptions options;
  options.min_size_px = 32;
  const ImagePyramid tiny(cv::Mat(20, 20, CV_8UC1, cv::Scalar(1)), options);
  EXPECT_EQ(tiny.num_levels(), 1);
}

TEST(ImagePyramid, LevelZeroSharesTheInput) {
  const cv::Mat image = Checkerboard(64, 48);
  const ImagePyramid pyramid(image, {});
  EXPECT_EQ(pyramid.level(0).data, image.data);
}

TEST(ImagePyramid, LowPassFiltersBeforeSubsampling) {
  // A one-pixel checkerboard is above the Nyquist limit of every coarser level: subsampling
  // alone would keep 0/255, a proper low-pass gives mid grey.
  const ImagePyramid pyramid(Checkerboard(160, 128), {});
  ASSERT_EQ(pyramid.num_levels(), 4);
  for (int l = 1; l < pyramid.num_levels(); ++l) {
    double min_value, max_value;
    cv::minMaxLoc(pyramid.level(l), &min_value, &max_value);
    EXPECT_GE(min_value, 100.0) << "level " << l;
    EXPECT_LE(max_value, 155.0) << "level " << l;
  }
}

TEST(ImagePyramid, LevelsAreSuccessivePyrDowns) {
  cv::Mat image(97, 130, CV_8UC1);
  cv::randu(image, 0, 256);  // cv::theRNG() has a fixed default seed
  const ImagePyramid pyramid(image, {});
  cv::Mat expected = image;
  for (int l = 1; l < pyramid.num_levels(); ++l) {
    cv::pyrDown(expected, expected);
    EXPECT_EQ(cv::norm(pyramid.level(l), expected, cv::NORM_INF), 0.0) << "level " << l;
  }
}

TEST(ImagePyramid, ScaleMapsLevelPixelsOntoLevelZero) {
  // A smooth ramp v = 2u + 3 row: level l at pixel u reads the ramp at 2^l u.
  cv::Mat image(64, 256, CV_8UC1);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u)
      image.at<unsigned char>(v, u) = static_cast<uchar>(u / 2 + 3);
  }
  const ImagePyramid pyramid(image, {});
  for (int l = 0; l < pyramid.num_levels(); ++l) {
    EXPECT_EQ(pyramid.scale(l), static_cast<double>(1 << l));
    const Eigen::Vector2d uv_l(10.0, 5.0);
    const Eigen::Vector2d uv0 = pyramid.FromLevel(uv_l, l);
    EXPECT_EQ(pyramid.ToLevel(uv0, l), uv_l);
    // Away from the borders the blurred ramp equals the ramp at the mapped coordinate.
    EXPECT_NEAR(pyramid.level(l).at<unsigned char>(5, 10), uv0.x() / 2.0 + 3.0, 1.0)
        << "level " << l;
  }
}

TEST(ImagePyramid, RebuildsForANewImage) {
  ImagePyramid pyramid;
  EXPECT_EQ(pyramid.num_levels(), 0);
  pyramid.Build(cv::Mat(100, 100, CV_8UC1, cv::Scalar(10)));
  const cv::Mat old_level1 = pyramid.level(1);
  pyramid.Build(cv::Mat(100, 100, CV_8UC1, cv::Scalar(200)));
  EXPECT_EQ(pyramid.level(1).at<unsigned char>(3, 3), 200);
  EXPECT_EQ(old_level1.at<unsigned char>(3, 3), 10);  // levels handed out before stay intact
}

TEST(ImagePyramid, RejectsBadInputAndOptions) {
  EXPECT_THAT([] { ImagePyramid(cv::Mat(10, 10, CV_8UC3), {}); },
              ThrowsMessage<std::logic_error>(HasSubstr("8-bit grey image (CV_8UC1)")));
  EXPECT_THAT([] { ImagePyramid(cv::Mat(), {}); },
              ThrowsMessage<std::logic_error>(HasSubstr("non-empty image")));
  EXPECT_THAT([] { ImagePyramid(cv::Mat(10, 10, CV_8UC1), {.num_levels = 0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("num_levels = 0, must be >= 1")));
  ImagePyramid pyramid(cv::Mat(10, 10, CV_8UC1), {});
  EXPECT_THROW(pyramid.level(1), std::logic_error);
}

}  // namespace
}  // namespace mavis::features
