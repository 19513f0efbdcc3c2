#include "mavis/features/image_pyramid.h"

#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::features {

void ImagePyramidOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(num_levels, 1);
  MAVIS_CHECK_OPTION_GE(min_size_px, 1);
}

ImagePyramid::ImagePyramid(const ImagePyramidOptions& options) : options_(options) {
  options_.Check();
}

ImagePyramid::ImagePyramid(const cv::Mat& image, const ImagePyramidOptions& options)
    : ImagePyramid(options) {
  Build(image);
}

void ImagePyramid::Build(const cv::Mat& image) {
  MAVIS_CHECK(!image.empty(), "ImagePyramid needs a non-empty image");
  MAVIS_CHECK(image.type() == CV_8UC1, "ImagePyramid needs an 8-bit grey image (CV_8UC1), got {}",
              cv::typeToString(image.type()));
  // Fresh buffers every time: a caller may still hold (and share) the previous levels.
  levels_.clear();
  levels_.push_back(image);
  while (num_levels() < options_.num_levels) {
    const cv::Mat& prev = levels_.back();
    const cv::Size size((prev.cols + 1) / 2, (prev.rows + 1) / 2);
    if (size.width < options_.min_size_px || size.height < options_.min_size_px) break;
    cv::Mat next;
    cv::pyrDown(prev, next, size, cv::BORDER_REFLECT_101);
    levels_.push_back(next);
  }
}

const cv::Mat& ImagePyramid::level(int l) const {
  MAVIS_CHECK(l >= 0 && l < num_levels(), "pyramid level {} of {}", l, num_levels());
  return levels_[l];
}

double ImagePyramid::scale(int l) const {
  MAVIS_CHECK(l >= 0 && l < num_levels(), "pyramid level {} of {}", l, num_levels());
  return static_cast<double>(1 << l);
}

}  // namespace mavis::features
