// GridDetector options beyond Shi–Tomasi: the mask, FAST corners (both scores), sub-pixel
// refinement on a rendered checkerboard, and their input checks.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/features/grid_detector.h"
#include "test_images.h"

namespace mavis::features {
namespace {

using ::testing::HasSubstr;
using testing::RandomTexture;
using ::testing::ThrowsMessage;

TEST(GridDetector, MaskForbidsCorners) {
  const cv::Mat image = RandomTexture(320, 240, /*seed=*/31);
  cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 0, 160, 240)).setTo(0);    // left half
  mask(cv::Rect(200, 100, 60, 60)).setTo(0);  // a hole
  for (const CornerMethod method : {CornerMethod::kShiTomasi, CornerMethod::kFast}) {
    GridDetectorOptions options;
    options.method = method;
    options.max_features = 200;
    const std::vector<Corner> all = GridDetector(options).Detect(image);
    const std::vector<Corner> masked = GridDetector(options).Detect(image, {}, mask);
    ASSERT_GE(masked.size(), 40u);
    int left = 0;
    for (const Corner& c : all) left += c.uv_px.x() < 160 ? 1 : 0;
    EXPECT_GE(left, 40);  // the unmasked detector does use the left half
    for (const Corner& c : masked) {
      EXPECT_NE(
          mask.at<unsigned char>(static_cast<int>(c.uv_px.y()), static_cast<int>(c.uv_px.x())), 0)
          << c.uv_px.transpose();
    }
  }
}

TEST(GridDetector, FastCornersSpreadOverTheGrid) {
  const cv::Mat image = RandomTexture(320, 240, /*seed=*/32);
  for (const FastScore score : {FastScore::kMinEigenvalue, FastScore::kFastResponse}) {
    GridDetectorOptions options;
    options.method = CornerMethod::kFast;
    options.fast_score = score;
    options.fast_threshold = 10;
    options.max_features = 150;
    const GridDetector detector(options);
    const DetectorGrid grid = detector.Grid(image.size());
    const std::vector<Corner> corners = detector.Detect(image);
    EXPECT_GE(static_cast<int>(corners.size()), 0.85 * grid.num_cells());
    std::vector<int> per_cell(grid.num_cells(), 0);
    int per_quadrant[4] = {0, 0, 0, 0};
    for (size_t i = 0; i < corners.size(); ++i) {
      ++per_cell[grid.CellOf(corners[i].uv_px)];
      ++per_quadrant[(corners[i].uv_px.x() >= 160 ? 1 : 0) + (corners[i].uv_px.y() >= 120 ? 2 : 0)];
      EXPECT_GT(corners[i].score, 0.0);
      for (size_t k = 0; k < i; ++k) {
        EXPECT_GE((corners[k].uv_px - corners[i].uv_px).norm(), options.min_distance_px);
      }
    }
    for (int c = 0; c < grid.num_cells(); ++c) EXPECT_LE(per_cell[c], 1);
    for (int q = 0; q < 4; ++q) EXPECT_GE(per_quadrant[q], 0.2 * corners.size()) << q;
    // Every FAST corner is a FAST corner of cv::FAST at this threshold.
    std::vector<cv::KeyPoint> fast;
    cv::FAST(image, fast, options.fast_threshold, true);
    for (const Corner& c : corners) {
      bool found = false;
      for (const cv::KeyPoint& k : fast) {
        if (std::abs(k.pt.x - c.uv_px.x()) < 0.5 && std::abs(k.pt.y - c.uv_px.y()) < 0.5) {
          found = true;
          if (score == FastScore::kFastResponse) {
            EXPECT_DOUBLE_EQ(c.score, k.response);
          }
        }
      }
      EXPECT_TRUE(found) << c.uv_px.transpose();
    }
  }
}

TEST(GridDetector, FastOnAFlatImageFindsNothing) {
  const cv::Mat flat(120, 160, CV_8UC1, cv::Scalar(90));
  EXPECT_TRUE(GridDetector({.method = CornerMethod::kFast}).Detect(flat).empty());
}

// A checkerboard of 20 px squares whose corners sit at (x0 + 20 i, y0 + 20 j), rendered at 16x
// and area-averaged (so the corners fall between pixels), then blurred by sigma 1 px.
cv::Mat Checkerboard(double x0, double y0, int width, int height) {
  constexpr int kUp = 16;
  cv::Mat big(height * kUp, width * kUp, CV_8UC1);
  for (int v = 0; v < big.rows; ++v) {
    for (int u = 0; u < big.cols; ++u) {
      // Pixel centre (u, v) of the big image sits at ((u + 0.5) / kUp - 0.5) in the small one.
      const double x = (u + 0.5) / kUp - 0.5 - x0;
      const double y = (v + 0.5) / kUp - 0.5 - y0;
      const bool odd =
          (static_cast<int>(std::floor(x / 20.0)) + static_cast<int>(std::floor(y / 20.0))) & 1;
      big.at<unsigned char>(v, u) = odd ? 200 : 50;
    }
  }
  cv::Mat small;
  cv::resize(big, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  // The lens: without it an edge is a one-pixel ramp, on which cornerSubPix's gradients are
  // biased by ~0.1 px towards the pixel centre.
  cv::GaussianBlur(small, small, cv::Size(0, 0), 1.0);
  return small;
}

TEST(GridDetector, SubPixelRefinementFindsCheckerboardCorners) {
  const double x0 = 10.3, y0 = 10.65;
  const cv::Mat image = Checkerboard(x0, y0, 200, 160);
  auto error = [&](const Eigen::Vector2d& uv) {
    const double i = std::round((uv.x() - x0) / 20.0), j = std::round((uv.y() - y0) / 20.0);
    return (uv - Eigen::Vector2d(x0 + 20 * i, y0 + 20 * j)).norm();
  };
  GridDetectorOptions options;
  options.cell_size_px = 20;
  options.max_features = 200;
  options.border_px = 12;
  const std::vector<Corner> coarse = GridDetector(options).Detect(image);
  options.subpixel = true;
  const std::vector<Corner> fine = GridDetector(options).Detect(image);
  ASSERT_EQ(coarse.size(), fine.size());
  ASSERT_GE(fine.size(), 40u);
  double coarse_max = 0.0, fine_max = 0.0, fine_sum2 = 0.0;
  for (size_t i = 0; i < fine.size(); ++i) {
    coarse_max = std::max(coarse_max, error(coarse[i].uv_px));
    fine_max = std::max(fine_max, error(fine[i].uv_px));
    fine_sum2 += error(fine[i].uv_px) * error(fine[i].uv_px);
  }
  EXPECT_GT(coarse_max, 0.3);  // integer pixels are up to 0.5 px off
  EXPECT_LT(fine_max, 0.1);    // measured 0.067: cornerSubPix's own bias on this board
  EXPECT_LT(std::sqrt(fine_sum2 / fine.size()), 0.08);
}

TEST(GridDetector, RejectsABadMaskAndBadFastOptions) {
  const cv::Mat image = RandomTexture(160, 120, /*seed=*/33);
  const GridDetector detector;
  const cv::Mat small_mask(60, 80, CV_8UC1, cv::Scalar(1));
  EXPECT_THAT([&] { detector.Detect(image, {}, small_mask); },
              ThrowsMessage<std::logic_error>(HasSubstr("mask must be CV_8UC1")));
  const cv::Mat float_mask(image.size(), CV_32F, cv::Scalar(1));
  EXPECT_THAT([&] { detector.Detect(image, {}, float_mask); },
              ThrowsMessage<std::logic_error>(HasSubstr("mask must be CV_8UC1")));
  EXPECT_THAT([] { GridDetector({.fast_threshold = 0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("fast_threshold")));
  EXPECT_THAT([] { GridDetector({.subpixel_half_window_px = 1}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("subpixel_half_window_px")));
}

}  // namespace
}  // namespace mavis::features
