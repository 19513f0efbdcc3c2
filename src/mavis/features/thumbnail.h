#pragma once

// Small blurred images for keyframe retrieval (relocalisation, ch.4; as PTAM's small blurry
// images): the thesis reduces a frame to 0.3 scale and then to 100 px width and picks the
// keyframe whose thumbnail differs least from the query's.
//
// MakeThumbnail area-averages the image down to width_px (one anti-aliased step, the same as
// the thesis' two), blurs it by a Gaussian of blur_sigma_px thumbnail pixels (so a few pixels
// of misalignment cost little) and subtracts its mean (invariant to a brightness offset); with
// normalize_contrast it is also divided by its standard deviation (invariant to a gain, i.e.
// to exposure changes). ThumbnailCost is the mean squared difference per pixel; for normalised
// thumbnails it equals 2 (1 - normalised cross-correlation), in [0, 4].

#include <opencv2/core/mat.hpp>

namespace mavis::features {

struct ThumbnailOptions {
  int width_px = 100;
  double blur_sigma_px = 1.0;  // in thumbnail pixels; 0: no blur
  bool normalize_contrast = true;

  void Check() const;
};

// `image`: CV_8UC1, not empty (else MAVIS_CHECK). Returns CV_32FC1, width_px wide, the height
// keeping the aspect ratio (at least 1).
cv::Mat MakeThumbnail(const cv::Mat& image, const ThumbnailOptions& options = {});
inline cv::Mat MakeThumbnail(const cv::Mat& image, int width_px) {
  ThumbnailOptions options;
  options.width_px = width_px;
  return MakeThumbnail(image, options);
}

// Mean squared difference per pixel of two thumbnails of one size (CV_32FC1; else MAVIS_CHECK).
double ThumbnailCost(const cv::Mat& a, const cv::Mat& b);

}  // namespace mavis::features
