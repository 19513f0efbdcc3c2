#pragma once

// ImagePyramid: 8-bit grey images at halving resolutions for coarse-to-fine tracking (KLT) and
// multi-scale detection. Level 0 is the input (sharing its pixels, no copy); level l+1 is
// level l blurred by the 5x5 Gaussian of cv::pyrDown and subsampled, ((w+1)/2) x ((h+1)/2).
// pyrDown keeps the even pixels, so with OpenCV's pixel-centre convention a level-l pixel
// (u, v) sits at 2^l (u, v) in level 0, exactly: scale(l) = 2^l.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace mavis::features {

struct ImagePyramidOptions {
  int num_levels = 4;    // at most this many levels, level 0 included
  int min_size_px = 16;  // a level whose width or height would be below this is not built

  void Check() const;
};

class ImagePyramid {
 public:
  explicit ImagePyramid(const ImagePyramidOptions& options = {});
  // Builds the pyramid of `image` (CV_8UC1, not empty; else MAVIS_CHECK fails).
  ImagePyramid(const cv::Mat& image, const ImagePyramidOptions& options);

  // Rebuilds for a new image (levels >= 1 in new buffers, so levels handed out before stay
  // intact). An input smaller than min_size_px still gives level 0.
  void Build(const cv::Mat& image);

  int num_levels() const { return static_cast<int>(levels_.size()); }
  const cv::Mat& level(int l) const;
  // Level-0 pixels per level-l pixel: 2^l.
  double scale(int l) const;
  // Pixel coordinates between level 0 and level l (u_0 = scale(l) u_l).
  Eigen::Vector2d ToLevel(const Eigen::Vector2d& uv0, int l) const { return uv0 / scale(l); }
  Eigen::Vector2d FromLevel(const Eigen::Vector2d& uv_l, int l) const { return uv_l * scale(l); }

  const ImagePyramidOptions& options() const { return options_; }

 private:
  ImagePyramidOptions options_;
  std::vector<cv::Mat> levels_;
};

}  // namespace mavis::features
