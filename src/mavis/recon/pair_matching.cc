#include "mavis/recon/pair_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>

#include "mavis/base/errors.h"
#include "mavis/geometry/essential.h"
#include "mavis/recon/sfm_problem.h"

namespace mavis::recon {

void MatchingOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(sequential_overlap, 0);
  MAVIS_CHECK_OPTION_GT(max_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(max_ratio, 1.0);
  MAVIS_CHECK_OPTION_GT(max_distance, 0.0);
  MAVIS_CHECK_OPTION_GT(max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_inliers, 8);
  MAVIS_CHECK_OPTION_GE(min_inlier_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(min_inlier_ratio, 1.0);
  MAVIS_CHECK_OPTION_GT(max_ransac_iterations, 0);
  MAVIS_CHECK_OPTION_GE(num_threads, 0);
}

std::vector<std::pair<int, int>> SelectPairs(int num_images, const MatchingOptions& options) {
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < num_images; ++i) {
    for (int j = i + 1; j < num_images; ++j) {
      bool take = options.selection == PairSelection::kExhaustive;
      if (!take) {
        const int forward = j - i;
        const int wrapped = num_images - forward;
        take = forward <= options.sequential_overlap ||
               (options.sequential_loop && wrapped <= options.sequential_overlap);
      }
      if (take) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

std::vector<FeatureMatch> MatchDescriptors(const cv::Mat& descriptors1, const cv::Mat& descriptors2,
                                           const MatchingOptions& options) {
  std::vector<FeatureMatch> matches;
  const int n1 = descriptors1.rows, n2 = descriptors2.rows;
  if (n1 < 2 || n2 < 2) return matches;
  MAVIS_CHECK(descriptors1.type() == CV_32F && descriptors2.type() == CV_32F &&
              descriptors1.cols == descriptors2.cols && descriptors1.isContinuous() &&
              descriptors2.isContinuous());
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMatrix> d1(descriptors1.ptr<float>(), n1, descriptors1.cols);
  const Eigen::Map<const RowMatrix> d2(descriptors2.ptr<float>(), n2, descriptors2.cols);
  // For unit vectors |a - b|^2 = 2 - 2 a.b: the largest dot products are the nearest neighbours,
  // and one matrix product gives both directions. Blocks of rows bound the memory.
  constexpr int kBlock = 1024;
  std::vector<int> best12(n1, -1);
  std::vector<float> s1_best(n1, -2.f), s1_second(n1, -2.f);
  std::vector<int> best21(n2, -1);
  std::vector<float> s2_best(n2, -2.f);
  RowMatrix scores;
  for (int r0 = 0; r0 < n1; r0 += kBlock) {
    const int rows = std::min(kBlock, n1 - r0);
    scores.noalias() = d1.middleRows(r0, rows) * d2.transpose();
    for (int r = 0; r < rows; ++r) {
      const float* s = scores.row(r).data();
      float best = -2.f, second = -2.f;
      int arg = -1;
      for (int c = 0; c < n2; ++c) {
        const float v = s[c];
        if (v > best) {
          second = best;
          best = v;
          arg = c;
        } else if (v > second) {
          second = v;
        }
        if (v > s2_best[c]) {
          s2_best[c] = v;
          best21[c] = r0 + r;
        }
      }
      best12[r0 + r] = arg;
      s1_best[r0 + r] = best;
      s1_second[r0 + r] = second;
    }
  }
  const double ratio2 = options.max_ratio * options.max_ratio;
  const double max_d2 = options.max_distance * options.max_distance;
  for (int i = 0; i < n1; ++i) {
    const int j = best12[i];
    if (j < 0) continue;
    const double dist2_best = std::max(0.0, 2.0 - 2.0 * s1_best[i]);
    const double dist2_second = std::max(0.0, 2.0 - 2.0 * s1_second[i]);
    if (dist2_best > max_d2) continue;
    if (!(dist2_best < ratio2 * dist2_second)) continue;  // also rejects exact ties
    if (options.mutual && best21[j] != i) continue;
    matches.push_back({i, j});
  }
  return matches;
}

ImagePairMatches VerifyMatches(int image1, int image2, const SparseCamera& camera1,
                               const SparseCamera& camera2, const ImageFeatures& features1,
                               const ImageFeatures& features2,
                               const std::vector<FeatureMatch>& putative,
                               const MatchingOptions& options) {
  ImagePairMatches result;
  result.image1 = image1;
  result.image2 = image2;
  result.num_putative = static_cast<int>(putative.size());
  if (result.num_putative < options.min_inliers) {
    result.message =
        fmt::format("{} putative matches < {}", result.num_putative, options.min_inliers);
    return result;
  }
  std::vector<Eigen::Vector2d> uv1(putative.size()), uv2(putative.size());
  for (std::size_t k = 0; k < putative.size(); ++k) {
    uv1[k] = features1.uv_px[putative[k].feature1];
    uv2[k] = features2.uv_px[putative[k].feature2];
  }
  std::vector<char> mask(putative.size(), 0);
  if (options.model == VerificationModel::kEssential) {
    const std::vector<Eigen::Vector2d> x1 = NormalizePoints(camera1, uv1);
    const std::vector<Eigen::Vector2d> x2 = NormalizePoints(camera2, uv2);
    EssentialOptions eo;
    eo.max_error_px = options.max_error_px;
    eo.focal_px = 0.25 * (camera1.fx + camera1.fy + camera2.fx + camera2.fy);
    eo.ransac.max_iterations = options.max_ransac_iterations;
    eo.ransac.min_iterations = 50;
    eo.ransac.seed = options.seed + 7919u * static_cast<std::uint64_t>(image1) +
                     104729u * static_cast<std::uint64_t>(image2);
    const EssentialResult essential = EstimateEssential(x1, x2, eo);
    if (!essential.success) {
      result.message = "no essential matrix: " + essential.message;
      return result;
    }
    mask = essential.inlier_mask;
  } else {
    std::vector<cv::Point2d> p1(uv1.size()), p2(uv2.size());
    for (std::size_t k = 0; k < uv1.size(); ++k) {
      p1[k] = {uv1[k].x(), uv1[k].y()};
      p2[k] = {uv2[k].x(), uv2[k].y()};
    }
    // OpenCV's RANSAC draws from the thread's cv::theRNG(): seed it for the same result on every
    // run and thread.
    cv::theRNG().state = options.seed + 7919u * static_cast<std::uint64_t>(image1) +
                         104729u * static_cast<std::uint64_t>(image2) + 1;
    cv::Mat cv_mask;
    const cv::Mat F = cv::findFundamentalMat(p1, p2, cv::FM_RANSAC, options.max_error_px, 0.999,
                                             options.max_ransac_iterations, cv_mask);
    if (F.empty() || cv_mask.empty()) {
      result.message = "no fundamental matrix";
      return result;
    }
    for (std::size_t k = 0; k < putative.size(); ++k) mask[k] = cv_mask.at<std::uint8_t>(k) != 0;
  }
  const int num_inliers = static_cast<int>(std::count(mask.begin(), mask.end(), 1));
  const double ratio = static_cast<double>(num_inliers) / putative.size();
  if (num_inliers < options.min_inliers || ratio < options.min_inlier_ratio) {
    result.message = fmt::format(
        "{} of {} matches fit the epipolar geometry (need {} and {:.0f} %)", num_inliers,
        putative.size(), options.min_inliers, 100.0 * options.min_inlier_ratio);
    return result;
  }
  result.verified = true;
  for (std::size_t k = 0; k < putative.size(); ++k) {
    if (mask[k]) result.inliers.push_back(putative[k]);
  }
  return result;
}

std::vector<ImagePairMatches> MatchImagePairs(
    const std::vector<ImageFeatures>& features, const std::vector<SparseCamera>& cameras,
    const std::vector<int>& image_camera, const MatchingOptions& options,
    const std::function<void(int done, int total)>& progress) {
  options.Check();
  MAVIS_CHECK(image_camera.size() == features.size());
  const std::vector<std::pair<int, int>> pairs =
      SelectPairs(static_cast<int>(features.size()), options);
  const int n = static_cast<int>(pairs.size());
  std::vector<ImagePairMatches> results(n);
  const int threads = options.num_threads > 0 ? options.num_threads : cv::getNumThreads();
  const int chunk = std::max(1, 4 * threads);
  for (int first = 0; first < n; first += chunk) {
    const int last = std::min(n, first + chunk);
    cv::parallel_for_(
        cv::Range(first, last),
        [&](const cv::Range& range) {
          for (int k = range.start; k < range.end; ++k) {
            const auto [i, j] = pairs[k];
            const std::vector<FeatureMatch> putative =
                MatchDescriptors(features[i].descriptors, features[j].descriptors, options);
            results[k] =
                VerifyMatches(i, j, cameras.at(image_camera[i]), cameras.at(image_camera[j]),
                              features[i], features[j], putative, options);
          }
        },
        std::min(threads, last - first));
    if (progress) progress(last, n);
  }
  return results;
}

}  // namespace mavis::recon
