#include "mavis/slam/internal/image_descriptors.h"

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::slam::internal {
namespace {

constexpr float kOrbPatchSize = 31.0f;

cv::Ptr<cv::ORB> MakeOrb() {
  // One level, upright: descriptors of keyframe tracks and of query corners are comparable.
  return cv::ORB::create(/*nfeatures=*/1, /*scaleFactor=*/1.2f, /*nlevels=*/1,
                         /*edgeThreshold=*/19, /*firstLevel=*/0, /*WTA_K=*/2, cv::ORB::HARRIS_SCORE,
                         /*patchSize=*/31, /*fastThreshold=*/20);
}

cv::Mat Describe(const cv::Mat& image, std::vector<cv::KeyPoint>* keypoints) {
  cv::Mat descriptors;
  if (keypoints->empty()) return descriptors;
  MakeOrb()->compute(image, *keypoints, descriptors);
  return descriptors;
}

}  // namespace

cv::Mat MakeThumbnail(const cv::Mat& image, int width_px) {
  MAVIS_CHECK(!image.empty() && width_px > 0);
  const int height_px = std::max(
      1, static_cast<int>(std::lround(static_cast<double>(image.rows) * width_px / image.cols)));
  cv::Mat small;
  cv::resize(image, small, cv::Size(width_px, height_px), 0, 0, cv::INTER_AREA);
  cv::Mat f;
  small.convertTo(f, CV_32F);
  cv::GaussianBlur(f, f, cv::Size(5, 5), 1.0);
  f -= cv::mean(f)[0];
  return f;
}

double ThumbnailCost(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty() || a.size() != b.size()) return 1e9;
  const double norm = cv::norm(a, b, cv::NORM_L2);
  return norm / std::sqrt(static_cast<double>(a.total()));
}

cv::Mat DescribeAt(const cv::Mat& image, std::span<const Eigen::Vector2d> uv_px,
                   std::vector<int>* described) {
  std::vector<cv::KeyPoint> keypoints;
  keypoints.reserve(uv_px.size());
  for (int i = 0; i < static_cast<int>(uv_px.size()); ++i) {
    keypoints.emplace_back(
        cv::Point2f(static_cast<float>(uv_px[i].x()), static_cast<float>(uv_px[i].y())),
        kOrbPatchSize, 0.0f, 0.0f, 0, i);
  }
  cv::Mat descriptors = Describe(image, &keypoints);
  described->clear();
  for (const cv::KeyPoint& kp : keypoints) described->push_back(kp.class_id);
  return descriptors;
}

QueryFeatures DetectAndDescribe(const cv::Mat& image, int max_features, int fast_threshold) {
  std::vector<cv::KeyPoint> all;
  cv::FAST(image, all, fast_threshold, /*nonmaxSuppression=*/true);
  constexpr int kCols = 8, kRows = 6;
  std::vector<std::vector<cv::KeyPoint>> cells(kCols * kRows);
  for (const cv::KeyPoint& kp : all) {
    const int cx = std::clamp(static_cast<int>(kp.pt.x * kCols / image.cols), 0, kCols - 1);
    const int cy = std::clamp(static_cast<int>(kp.pt.y * kRows / image.rows), 0, kRows - 1);
    cells[cy * kCols + cx].push_back(kp);
  }
  const int per_cell = std::max(1, max_features / (kCols * kRows));
  std::vector<cv::KeyPoint> keypoints;
  for (auto& cell : cells) {
    std::stable_sort(cell.begin(), cell.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
      return a.response > b.response;
    });
    for (int i = 0; i < std::min<int>(per_cell, cell.size()); ++i) {
      cv::KeyPoint kp = cell[i];
      kp.size = kOrbPatchSize;
      kp.angle = 0.0f;
      kp.octave = 0;
      kp.class_id = static_cast<int>(keypoints.size());
      keypoints.push_back(kp);
    }
  }
  QueryFeatures out;
  out.descriptors = Describe(image, &keypoints);
  for (const cv::KeyPoint& kp : keypoints) out.uv_px.emplace_back(kp.pt.x, kp.pt.y);
  return out;
}

std::vector<std::pair<int, int>> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                                  double ratio, int max_distance) {
  std::vector<std::pair<int, int>> matches;
  if (query.empty() || train.rows < 2) return matches;
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(query, train, knn, 2);
  std::vector<int> best_query_for_train(train.rows, -1);
  std::vector<float> best_distance(train.rows, 1e9f);
  for (const auto& m : knn) {
    if (m.size() < 2) continue;
    if (m[0].distance > max_distance || m[0].distance > ratio * m[1].distance) continue;
    // One query per train descriptor: the closest.
    if (m[0].distance < best_distance[m[0].trainIdx]) {
      best_distance[m[0].trainIdx] = m[0].distance;
      best_query_for_train[m[0].trainIdx] = m[0].queryIdx;
    }
  }
  for (int t = 0; t < train.rows; ++t) {
    if (best_query_for_train[t] >= 0) matches.emplace_back(best_query_for_train[t], t);
  }
  return matches;
}

}  // namespace mavis::slam::internal
