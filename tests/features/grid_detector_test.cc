// GridDetector: spread (one corner per cell, minimum distance), masking by existing tracks, the
// score's gradient unit, thresholds on flat images, determinism and option checks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/features/grid_detector.h"
#include "test_images.h"

namespace mavis::features {
namespace {

using ::testing::HasSubstr;
using testing::RandomTexture;
using ::testing::ThrowsMessage;

TEST(GridDetector, AutomaticGridHasAboutMaxFeaturesCells) {
  const GridDetector detector({.max_features = 100});
  const DetectorGrid grid = detector.Grid(cv::Size(160, 120));
  EXPECT_EQ(grid.cols, 12);  // sqrt(19200 / 100) = 13.9 px cells: 11.5 x 8.7
  EXPECT_EQ(grid.rows, 9);
  EXPECT_DOUBLE_EQ(grid.cell_width_px * grid.cols, 160.0);
  EXPECT_DOUBLE_EQ(grid.cell_height_px * grid.rows, 120.0);
  EXPECT_EQ(grid.CellOf(Eigen::Vector2d(0, 0)), 0);
  EXPECT_EQ(grid.CellOf(Eigen::Vector2d(159.4, 119.4)), grid.num_cells() - 1);
  EXPECT_EQ(grid.CellOf(Eigen::Vector2d(-3, 500)), (grid.rows - 1) * grid.cols);  // clamped

  const DetectorGrid fixed = GridDetector({.cell_size_px = 32}).Grid(cv::Size(640, 480));
  EXPECT_EQ(fixed.cols, 20);
  EXPECT_EQ(fixed.rows, 15);
}

TEST(GridDetector, SpreadsOneCornerPerCellKeepingTheMinimumDistance) {
  const cv::Mat image = RandomTexture(320, 240, /*seed=*/3);
  GridDetectorOptions options;
  options.max_features = 150;
  options.min_distance_px = 10.0;
  const GridDetector detector(options);
  const DetectorGrid grid = detector.Grid(image.size());
  const std::vector<Corner> corners = detector.Detect(image);
  // A rich texture fills nearly every cell.
  EXPECT_GE(static_cast<int>(corners.size()), 0.9 * grid.num_cells());
  EXPECT_LE(static_cast<int>(corners.size()), options.max_features);
  std::vector<int> per_cell(grid.num_cells(), 0);
  for (size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2d& uv = corners[i].uv_px;
    ++per_cell[grid.CellOf(uv)];
    EXPECT_GE(uv.x(), options.border_px);
    EXPECT_GE(uv.y(), options.border_px);
    EXPECT_LE(uv.x(), image.cols - 1 - options.border_px);
    EXPECT_LE(uv.y(), image.rows - 1 - options.border_px);
    EXPECT_GE(corners[i].score, GridDetector::GradientToScore(options.min_corner_gradient));
    for (size_t k = 0; k < i; ++k) {
      EXPECT_GE((corners[k].uv_px - uv).norm(), options.min_distance_px) << i << " vs " << k;
    }
  }
  for (int c = 0; c < grid.num_cells(); ++c) EXPECT_LE(per_cell[c], 1) << "cell " << c;
  // Row-major cell order.
  for (size_t i = 1; i < corners.size(); ++i) {
    EXPECT_LT(grid.CellOf(corners[i - 1].uv_px), grid.CellOf(corners[i].uv_px));
  }
}

TEST(GridDetector, ScoresAreOpenCvsMinEigenvaluesAndCornersTheirLocalMaxima) {
  const cv::Mat image = RandomTexture(160, 120, /*seed=*/5);
  const GridDetector detector;
  cv::Mat score;
  cv::cornerMinEigenVal(image, score, 3, 3);
  const std::vector<Corner> corners = detector.Detect(image);
  ASSERT_GE(corners.size(), 80u);
  for (const Corner& corner : corners) {
    const int u = static_cast<int>(corner.uv_px.x());
    const int v = static_cast<int>(corner.uv_px.y());
    // Integer sums here, float ones in OpenCV: equal to float rounding.
    const double tolerance = 1e-5 * corner.score;
    EXPECT_NEAR(corner.score, score.at<float>(v, u), tolerance);
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        EXPECT_LE(score.at<float>(v + dv, u + du), corner.score + tolerance);
      }
    }
  }
}

TEST(GridDetector, MasksCellsThatHoldTracks) {
  const cv::Mat image = RandomTexture(160, 120, /*seed=*/7);
  GridDetectorOptions options;
  options.min_distance_px = 8.0;
  const GridDetector detector(options);
  const DetectorGrid grid = detector.Grid(image.size());
  const std::vector<Corner> all = detector.Detect(image);
  // Put an existing point in every other cell (at the cell centre).
  std::vector<Eigen::Vector2d> existing;
  std::vector<char> occupied(grid.num_cells(), 0);
  for (int c = 0; c < grid.num_cells(); c += 2) {
    existing.emplace_back(((c % grid.cols) + 0.5) * grid.cell_width_px,
                          ((c / grid.cols) + 0.5) * grid.cell_height_px);
    occupied[c] = 1;
  }
  const std::vector<Corner> fresh = detector.Detect(image, existing);
  EXPECT_GT(fresh.size(), 0u);
  EXPECT_LE(fresh.size(), all.size() - existing.size() / 2);
  for (const Corner& corner : fresh) {
    EXPECT_FALSE(occupied[grid.CellOf(corner.uv_px)]) << corner.uv_px.transpose();
    for (const Eigen::Vector2d& p : existing) {
      EXPECT_GE((p - corner.uv_px).norm(), options.min_distance_px);
    }
  }
  // The budget counts the existing points.
  options.max_features = static_cast<int>(existing.size()) + 3;
  EXPECT_EQ(GridDetector(options).Detect(image, existing).size(), 3u);
  options.max_features = static_cast<int>(existing.size());
  EXPECT_TRUE(GridDetector(options).Detect(image, existing).empty());
}

TEST(GridDetector, ScoreReadsAsTheWeakestRmsGradient) {
  // I = 100 + (u - 40)^2 + (v - 30)^2: gradient (2 du, 2 dv); over the 3x3 block at the apex
  // the structure tensor is isotropic with mean squared gradient per axis 4 * 6 / 9.
  cv::Mat image(60, 80, CV_8UC1);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      image.at<unsigned char>(v, u) = static_cast<unsigned char>(
          std::min(255, 100 + (u - 40) * (u - 40) + (v - 30) * (v - 30)));
    }
  }
  cv::Mat score;
  cv::cornerMinEigenVal(image, score, 3, 3);
  EXPECT_NEAR(GridDetector::ScoreToGradient(score.at<float>(30, 40)), 2.0 * std::sqrt(6.0 / 9.0),
              1e-5);
  EXPECT_NEAR(GridDetector::ScoreToGradient(GridDetector::GradientToScore(7.5)), 7.5, 1e-12);
}

TEST(GridDetector, FindsNothingOnFlatOrNoiseOnlyImages) {
  const GridDetector detector;
  EXPECT_TRUE(detector.Detect(cv::Mat(120, 160, CV_8UC1, cv::Scalar(128))).empty());
  cv::Mat noisy(120, 160, CV_8UC1);
  cv::theRNG().state = 42;
  cv::randn(noisy, 128, 1.0);  // sensor noise of 1 grey level: RMS gradient ~0.4 < 4
  EXPECT_TRUE(detector.Detect(noisy).empty());
  // ... but a single bright square gives its four corners.
  cv::Mat square(120, 160, CV_8UC1, cv::Scalar(40));
  cv::rectangle(square, cv::Rect(60, 40, 30, 30), cv::Scalar(200), cv::FILLED);
  const std::vector<Corner> corners = GridDetector({.min_distance_px = 4.0}).Detect(square);
  ASSERT_EQ(corners.size(), 4u);
  const Eigen::Vector2d expected[] = {{60, 40}, {89, 40}, {60, 69}, {89, 69}};
  for (const Eigen::Vector2d& e : expected) {
    double best = 1e9;
    for (const Corner& c : corners) best = std::min(best, (c.uv_px - e).norm());
    EXPECT_LE(best, 1.5) << e.transpose();
  }
}

TEST(GridDetector, IsDeterministic) {
  const cv::Mat image = RandomTexture(200, 150, /*seed=*/9);
  const std::vector<Corner> a = GridDetector().Detect(image);
  const std::vector<Corner> b = GridDetector().Detect(image.clone());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].uv_px, b[i].uv_px);
}

TEST(GridDetector, RejectsBadOptionsAndImages) {
  EXPECT_THAT([] { GridDetector({.block_size = 4}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("block_size = 4, must be odd")));
  EXPECT_THAT([] { GridDetector({.max_features = 0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("max_features = 0, must be > 0")));
  EXPECT_THAT([] { GridDetector({.quality_level = 1.5}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("quality_level")));
  const GridDetector detector;
  EXPECT_THAT([&] { detector.Detect(cv::Mat(10, 10, CV_32F)); },
              ThrowsMessage<std::logic_error>(HasSubstr("8-bit grey")));
  EXPECT_THAT([&] { detector.Detect(cv::Mat()); },
              ThrowsMessage<std::logic_error>(HasSubstr("non-empty")));
}

}  // namespace
}  // namespace mavis::features
