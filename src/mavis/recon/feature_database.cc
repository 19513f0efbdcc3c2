#include "mavis/recon/feature_database.h"

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::recon {

void SiftOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(max_features, 0);
  MAVIS_CHECK_OPTION_GE(min_features, 0);
  MAVIS_CHECK_OPTION_GT(contrast_threshold, 0.0);
  MAVIS_CHECK_OPTION_GT(min_features_contrast_scale, 0.0);
  MAVIS_CHECK_OPTION_GE(foreground_min_grey, 0);
  MAVIS_CHECK_OPTION_GE(foreground_dilate_px, 0);
  MAVIS_CHECK_OPTION_GT(edge_threshold, 0.0);
  MAVIS_CHECK_OPTION_GT(num_octave_layers, 0);
  MAVIS_CHECK_OPTION_GE(num_threads, 0);
}

ImageFeatures DetectSiftFeatures(const cv::Mat& image, const SiftOptions& options) {
  MAVIS_CHECK(!image.empty(), "empty image");
  MAVIS_CHECK(image.type() == CV_8UC1 || image.type() == CV_8UC3, "image type {}", image.type());
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  cv::Mat mask;
  if (options.foreground_min_grey > 0) {
    cv::threshold(grey, mask, options.foreground_min_grey - 1, 255, cv::THRESH_BINARY);
    if (options.foreground_dilate_px > 0) {
      const int k = 2 * options.foreground_dilate_px + 1;
      cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
    }
  }
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.max_features, options.num_octave_layers,
                                            options.contrast_threshold, options.edge_threshold);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(grey, mask.empty() ? cv::noArray() : cv::InputArray(mask), keypoints,
                         descriptors);
  if (static_cast<int>(keypoints.size()) < options.min_features) {
    sift = cv::SIFT::create(options.max_features, options.num_octave_layers,
                            options.min_features_contrast_scale * options.contrast_threshold,
                            options.edge_threshold);
    keypoints.clear();
    descriptors.release();
    sift->detectAndCompute(grey, mask.empty() ? cv::noArray() : cv::InputArray(mask), keypoints,
                           descriptors);
  }
  // OpenCV keeps the n best by response but may return ties beyond n; and it can emit the same
  // location twice with different orientations, which is fine for matching (the ratio test
  // handles near-duplicates poorly, so keep only the first of exact duplicates).
  ImageFeatures features;
  features.uv_px.reserve(keypoints.size());
  std::vector<int> keep;
  keep.reserve(keypoints.size());
  for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
    if (i > 0 && keypoints[i].pt == keypoints[i - 1].pt) continue;
    keep.push_back(i);
  }
  features.descriptors.create(static_cast<int>(keep.size()), 128, CV_32F);
  for (int r = 0; r < static_cast<int>(keep.size()); ++r) {
    const cv::KeyPoint& kp = keypoints[keep[r]];
    features.uv_px.emplace_back(kp.pt.x, kp.pt.y);
    const int u = std::clamp(static_cast<int>(std::lround(kp.pt.x)), 0, image.cols - 1);
    const int v = std::clamp(static_cast<int>(std::lround(kp.pt.y)), 0, image.rows - 1);
    if (image.channels() == 3) {
      const cv::Vec3b bgr = image.at<cv::Vec3b>(v, u);
      features.colors.emplace_back(bgr[2], bgr[1], bgr[0]);
    } else {
      const std::uint8_t g = image.at<std::uint8_t>(v, u);
      features.colors.emplace_back(g, g, g);
    }
    const float* src = descriptors.ptr<float>(keep[r]);
    float* dst = features.descriptors.ptr<float>(r);
    double norm = 0.0;
    if (options.root_sift) {
      double l1 = 0.0;
      for (int k = 0; k < 128; ++k) l1 += std::abs(src[k]);
      l1 = std::max(l1, 1e-12);
      for (int k = 0; k < 128; ++k) {
        dst[k] = static_cast<float>(std::sqrt(std::abs(src[k]) / l1));
        norm += dst[k] * dst[k];
      }
    } else {
      for (int k = 0; k < 128; ++k) {
        dst[k] = src[k];
        norm += dst[k] * dst[k];
      }
    }
    const float inv = static_cast<float>(1.0 / std::sqrt(std::max(norm, 1e-24)));
    for (int k = 0; k < 128; ++k) dst[k] *= inv;
  }
  return features;
}

std::vector<ImageFeatures> ExtractFeatures(
    const std::vector<cv::Mat>& images, const SiftOptions& options,
    const std::function<void(int done, int total)>& progress) {
  options.Check();
  const int n = static_cast<int>(images.size());
  std::vector<ImageFeatures> features(n);
  // Each image writes its own slot, so the result does not depend on the thread count; chunks
  // of num_threads images let the calling thread report progress between them.
  const int chunk =
      std::max(1, options.num_threads > 0 ? options.num_threads : cv::getNumThreads());
  for (int first = 0; first < n; first += chunk) {
    const int last = std::min(n, first + chunk);
    cv::parallel_for_(
        cv::Range(first, last),
        [&](const cv::Range& range) {
          for (int i = range.start; i < range.end; ++i) {
            features[i] = DetectSiftFeatures(images[i], options);
          }
        },
        last - first);
    if (progress) progress(last, n);
  }
  return features;
}

}  // namespace mavis::recon
