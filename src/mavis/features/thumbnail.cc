#include "mavis/features/thumbnail.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::features {

void ThumbnailOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(width_px, 4);
  MAVIS_CHECK_OPTION_GE(blur_sigma_px, 0.0);
}

cv::Mat MakeThumbnail(const cv::Mat& image, const ThumbnailOptions& options) {
  MAVIS_CHECK(!image.empty(), "MakeThumbnail needs a non-empty image");
  MAVIS_CHECK(image.type() == CV_8UC1, "MakeThumbnail needs an 8-bit grey image, got {}",
              cv::typeToString(image.type()));
  options.Check();
  const int height =
      std::max(1, static_cast<int>(std::lround(static_cast<double>(options.width_px) * image.rows /
                                               image.cols)));
  cv::Mat small;
  image.convertTo(small, CV_32F);
  cv::resize(small, small, cv::Size(options.width_px, height), 0, 0, cv::INTER_AREA);
  if (options.blur_sigma_px > 0.0) {
    cv::GaussianBlur(small, small, cv::Size(0, 0), options.blur_sigma_px, options.blur_sigma_px,
                     cv::BORDER_REFLECT_101);
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(small, mean, stddev);
  double scale = 1.0;
  // A flat image stays flat (all zeros) rather than being blown up from rounding noise.
  if (options.normalize_contrast) scale = stddev[0] > 1e-3 ? 1.0 / stddev[0] : 0.0;
  small.convertTo(small, CV_32F, scale, -mean[0] * scale);
  return small;
}

double ThumbnailCost(const cv::Mat& a, const cv::Mat& b) {
  MAVIS_CHECK(!a.empty() && a.type() == CV_32FC1 && b.type() == CV_32FC1 && a.size() == b.size(),
              "ThumbnailCost needs two CV_32FC1 thumbnails of one size, got {} {}x{} and {} {}x{}",
              cv::typeToString(a.type()), a.cols, a.rows, cv::typeToString(b.type()), b.cols,
              b.rows);
  const double ssd = cv::norm(a, b, cv::NORM_L2SQR);
  return ssd / static_cast<double>(a.total());
}

}  // namespace mavis::features
