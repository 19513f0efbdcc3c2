#pragma once

// What relocalisation compares: small blurred zero-mean thumbnails (keyframe retrieval, as
// PTAM's small blurry images and the thesis' 100 px thumbnails) and upright ORB descriptors at
// FAST corners (query) or at track pixels (keyframes), matched by Hamming distance with Lowe's
// ratio. Upright (angle 0) on both sides: a multirotor camera rolls little, and orientation
// estimation would only add ambiguity.

#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace mavis::slam::internal {

// CV_32F thumbnail `width_px` wide, Gaussian-blurred, mean subtracted.
cv::Mat MakeThumbnail(const cv::Mat& image, int width_px);
// RMS grey-level difference of two thumbnails of the same size.
double ThumbnailCost(const cv::Mat& a, const cv::Mat& b);

// ORB descriptors (rows of 32 bytes) at pixels; *described receives the index of the pixel each
// row belongs to (pixels too close to the border are skipped).
cv::Mat DescribeAt(const cv::Mat& image, std::span<const Eigen::Vector2d> uv_px,
                   std::vector<int>* described);

struct QueryFeatures {
  std::vector<Eigen::Vector2d> uv_px;
  cv::Mat descriptors;
};
// The strongest FAST corners spread over an 8x6 grid, described.
QueryFeatures DetectAndDescribe(const cv::Mat& image, int max_features, int fast_threshold);

// (query row, train row) pairs passing the ratio test and a distance bound.
std::vector<std::pair<int, int>> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                                  double ratio, int max_distance = 80);

}  // namespace mavis::slam::internal
