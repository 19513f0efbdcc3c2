#pragma once

// GridDetector: Shi–Tomasi (or FAST) corners spread over the image by a grid, at most one new
// corner per cell, for trackers that keep features alive across frames (KLT in vo and slam) and
// for the query frames of relocalisation (FAST + ORB, features/orb.h).
//
// The corner score is the smaller eigenvalue of the 2x2 structure tensor over block_size x
// block_size pixels, as cv::cornerMinEigenVal computes it for an 8-bit image (computed here,
// per cell, with exact integer sums: a few microseconds per cell). For Sobel-3
// gradients that value is independent of block_size and equals 4 g^2 / 255^2, where g is the RMS
// image gradient (grey levels per pixel) along the weakest direction of the block; the absolute
// threshold is stated as that gradient, min_corner_gradient, so that it reads in grey levels.
//
// Cells that already hold one of the caller's points (live tracks) are masked out: only empty
// cells get a new corner. Every new corner keeps min_distance_px from the caller's points and
// from the other new corners. An optional mask (CV_8UC1, image size; 0 = forbidden) keeps corners
// off pixels the caller excludes (the vehicle's own body, an overlay, a region already mapped).
//
// FAST (method = kFast): cv::FAST segment-test corners with non-maximum suppression, each scored
// by the same minimum eigenvalue (so quality_level and min_corner_gradient keep their meaning)
// or by the FAST response (then only quality_level applies). Sub-pixel refinement
// (cv::cornerSubPix, about a 10x10 window) is optional; without it corners sit on integer pixels.
//
// Pixels: OpenCV convention (docs/conventions.md). Deterministic: no randomness, the same image,
// points and mask give the same corners.

#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace mavis::features {

enum class CornerMethod { kShiTomasi, kFast };
enum class FastScore { kMinEigenvalue, kFastResponse };

struct GridDetectorOptions {
  // Cell side; 0 chooses it so that the grid has about max_features cells.
  int cell_size_px = 0;
  // Bound on the caller's points plus the new corners; the strongest new corners win.
  int max_features = 150;
  double min_distance_px = 6.0;
  // A corner's score must reach quality_level times the best score in the scanned cells ...
  double quality_level = 0.01;
  // ... and the absolute floor, as the weakest-direction RMS gradient (grey levels / px).
  double min_corner_gradient = 4.0;
  int block_size = 3;  // structure tensor window, odd
  // No corner closer to the image border (the KLT window needs room); at least
  // block_size / 2 + 3, where the score's support fits in the image.
  int border_px = 6;

  CornerMethod method = CornerMethod::kShiTomasi;
  int fast_threshold = 20;  // cv::FAST intensity difference, grey levels, in [1, 254]
  FastScore fast_score = FastScore::kMinEigenvalue;
  // cv::cornerSubPix on the chosen corners, window (2 h + 1)^2 with h = subpixel_half_window_px
  // (5: 11x11, the thesis' 10x10). A refinement that moves a corner farther than h is dropped.
  bool subpixel = false;
  int subpixel_half_window_px = 5;

  void Check() const;
};

// The grid over a given image size. Cells are cols x rows equal rectangles covering the image.
struct DetectorGrid {
  int cols = 1;
  int rows = 1;
  double cell_width_px = 1.0;
  double cell_height_px = 1.0;

  int num_cells() const { return cols * rows; }
  // Index of the cell holding pixel uv (clamped into the grid), row-major.
  int CellOf(const Eigen::Vector2d& uv) const;
};

struct Corner {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // integer pixel centre (unless subpixel)
  double score = 0.0;  // cv::cornerMinEigenVal value, or the FAST response (kFastResponse)
};

class GridDetector {
 public:
  explicit GridDetector(const GridDetectorOptions& options = {});

  DetectorGrid Grid(const cv::Size& image_size) const;

  // New corners in the empty cells of `image` (CV_8UC1, not empty: else MAVIS_CHECK), in
  // row-major cell order. `existing` are the points already tracked (pixels). `mask`: empty,
  // or CV_8UC1 of the image size (else MAVIS_CHECK) where 0 forbids a corner.
  std::vector<Corner> Detect(const cv::Mat& image, std::span<const Eigen::Vector2d> existing = {},
                             const cv::Mat& mask = cv::Mat()) const;

  // The corner score as an RMS gradient in grey levels per pixel, and back.
  static double ScoreToGradient(double score);
  static double GradientToScore(double gradient);

  const GridDetectorOptions& options() const { return options_; }

 private:
  void Refine(const cv::Mat& image, std::vector<Corner>* corners) const;

  GridDetectorOptions options_;
};

}  // namespace mavis::features
