#include "mavis/features/sift.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <opencv2/features2d.hpp>

#include "mavis/base/errors.h"

namespace mavis::features {

void SiftOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(max_features, 0);
  MAVIS_CHECK_OPTION_GT(contrast_threshold, 0.0);
  MAVIS_CHECK_OPTION_GT(edge_threshold, 1.0);
  MAVIS_CHECK_OPTION_GE(num_octave_layers, 1);
  MAVIS_CHECK_OPTION_GT(sigma, 0.0);
}

SiftFeatures DetectSift(const cv::Mat& image, const SiftOptions& options, const cv::Mat& mask) {
  MAVIS_CHECK(!image.empty(), "DetectSift needs a non-empty image");
  MAVIS_CHECK(image.type() == CV_8UC1, "DetectSift needs an 8-bit grey image, got {}",
              cv::typeToString(image.type()));
  MAVIS_CHECK(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == image.size()),
              "DetectSift mask must be CV_8UC1 of the image size");
  options.Check();
  const cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(/*nfeatures=*/0, options.num_octave_layers, options.contrast_threshold,
                       options.edge_threshold, options.sigma);
  std::vector<cv::KeyPoint> keypoints;
  sift->detect(image, keypoints, mask);
  auto key = [](const cv::KeyPoint& k) {
    return std::make_tuple(-k.response, k.pt.y, k.pt.x, -k.size, k.angle, k.octave);
  };
  std::sort(keypoints.begin(), keypoints.end(),
            [&](const cv::KeyPoint& a, const cv::KeyPoint& b) { return key(a) < key(b); });
  if (options.max_features > 0 && static_cast<int>(keypoints.size()) > options.max_features) {
    keypoints.resize(options.max_features);
  }
  SiftFeatures out;
  cv::Mat descriptors;
  if (!keypoints.empty()) sift->compute(image, keypoints, descriptors);
  MAVIS_CHECK(static_cast<int>(keypoints.size()) == descriptors.rows,
              "cv::SIFT described {} of {} keypoints", descriptors.rows, keypoints.size());
  if (descriptors.empty()) descriptors.create(0, kSiftDescriptorSize, CV_32F);
  for (int i = 0; i < descriptors.rows; ++i) {
    float* d = descriptors.ptr<float>(i);
    if (options.root_sift) {
      double l1 = 0.0;
      for (int k = 0; k < descriptors.cols; ++k) l1 += std::abs(d[k]);
      const double inv = l1 > 0.0 ? 1.0 / l1 : 0.0;
      for (int k = 0; k < descriptors.cols; ++k) {
        d[k] = static_cast<float>(std::sqrt(std::abs(d[k]) * inv));
      }
    } else {
      double l2 = 0.0;
      for (int k = 0; k < descriptors.cols; ++k) l2 += static_cast<double>(d[k]) * d[k];
      const double inv = l2 > 0.0 ? 1.0 / std::sqrt(l2) : 0.0;
      for (int k = 0; k < descriptors.cols; ++k) d[k] = static_cast<float>(d[k] * inv);
    }
  }
  out.descriptors = descriptors;
  out.keypoints.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) {
    out.keypoints.push_back({.uv_px = Eigen::Vector2d(k.pt.x, k.pt.y),
                             .size_px = k.size,
                             .angle_rad = k.angle * CV_PI / 180.0,
                             .response = k.response,
                             .octave = k.octave});
  }
  return out;
}

}  // namespace mavis::features
