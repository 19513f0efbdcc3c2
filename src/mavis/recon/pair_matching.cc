#include "mavis/recon/pair_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include "mavis/base/errors.h"
#include "mavis/geometry/essential.h"
#include "mavis/geometry/se3.h"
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
  MAVIS_CHECK_OPTION_GE(guided_rounds, 0);
  MAVIS_CHECK_OPTION_GT(guided_max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GT(guided_max_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(guided_max_ratio, 1.0);
  MAVIS_CHECK_OPTION_GT(guided_max_distance, 0.0);
  MAVIS_CHECK_OPTION_GE(num_threads, 0);
}

namespace {

std::uint64_t PairSeed(const MatchingOptions& options, int image1, int image2) {
  return options.seed + 7919u * static_cast<std::uint64_t>(image1) +
         104729u * static_cast<std::uint64_t>(image2);
}

}  // namespace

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
    eo.ransac.seed = PairSeed(options, image1, image2);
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

namespace {

// Depths (unit baseline) of the rays' closest approach, when both are positive.
std::optional<Eigen::Vector2d> RayDepths(const Eigen::Vector3d& Rf1, const Eigen::Vector3d& f2,
                                         const Eigen::Vector3d& t) {
  // d1 R f1 + t = d2 f2 in the least-squares sense.
  const double a = Rf1.squaredNorm(), b = -Rf1.dot(f2), c = f2.squaredNorm();
  const double det = a * c - b * b;
  if (det <= 1e-12 * a * c) return std::nullopt;
  const double r1 = -Rf1.dot(t), r2 = f2.dot(t);
  const Eigen::Vector2d depths((c * r1 - b * r2) / det, (a * r2 - b * r1) / det);
  if (depths.x() <= 0.0 || depths.y() <= 0.0) return std::nullopt;
  return depths;
}

struct DepthWindow {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();
  Eigen::Vector2d hi = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
};

// The depths of the verified matches in both cameras (10th to 90th percentile), widened by
// `widen` times that range on each side: a wrong match on the epipolar line of a true one lands
// in front of or behind the scene the verified matches span.
DepthWindow MakeDepthWindow(const std::vector<Eigen::Vector2d>& m1,
                            const std::vector<Eigen::Vector2d>& m2, const SE3d& T_2_1,
                            double widen) {
  DepthWindow window;
  const Eigen::Matrix3d R = T_2_1.rotation().matrix();
  std::vector<double> d1, d2;
  for (std::size_t k = 0; k < m1.size(); ++k) {
    const auto d = RayDepths(R * m1[k].homogeneous(), m2[k].homogeneous(), T_2_1.translation());
    if (!d) continue;
    d1.push_back(d->x());
    d2.push_back(d->y());
  }
  if (d1.size() < 5 || widen <= 0.0) return window;
  for (int c = 0; c < 2; ++c) {
    std::vector<double>& d = c == 0 ? d1 : d2;
    std::sort(d.begin(), d.end());
    const double lo = d[d.size() / 10], hi = d[d.size() - 1 - d.size() / 10];
    window.lo(c) = lo - widen * (hi - lo);
    window.hi(c) = hi + widen * (hi - lo);
  }
  return window;
}

// Matches within the epipolar band of E (x2^T E x1 = 0) whose rays meet in front of both
// cameras of T_2_1 inside the depth window: nearest neighbour among the band's candidates, ratio
// test against the second nearest on the band, distance bound, mutual check.
std::vector<FeatureMatch> MatchInEpipolarBand(const Eigen::Matrix3d& E, const SE3d& T_2_1,
                                              const DepthWindow& window,
                                              const std::vector<Eigen::Vector2d>& x1,
                                              const std::vector<Eigen::Vector2d>& x2,
                                              const cv::Mat& descriptors1,
                                              const cv::Mat& descriptors2, double max_sampson2,
                                              const MatchingOptions& options) {
  const int n1 = static_cast<int>(x1.size()), n2 = static_cast<int>(x2.size());
  const Eigen::Matrix3d R = T_2_1.rotation().matrix();
  const Eigen::Vector3d t = T_2_1.translation();
  // Epipolar lines of image-2 features in image 1 (E^T x2), their first two components' norms.
  std::vector<Eigen::Vector3d> lines2(n2);
  std::vector<double> norm2(n2);
  for (int j = 0; j < n2; ++j) {
    lines2[j] = E.transpose() * x2[j].homogeneous();
    norm2[j] = lines2[j].head<2>().squaredNorm();
  }
  std::vector<float> best1(n1, -2.f), second1(n1, -2.f), best2(n2, -2.f);
  std::vector<int> arg1(n1, -1), arg2(n2, -1);
  const int dims = descriptors1.cols;
  for (int i = 0; i < n1; ++i) {
    const Eigen::Vector3d f1 = x1[i].homogeneous();
    const Eigen::Vector3d line1 = E * f1;  // in image 2
    const double norm1 = line1.head<2>().squaredNorm();
    const Eigen::Vector3d Rf1 = R * f1;
    const float* d1 = descriptors1.ptr<float>(i);
    for (int j = 0; j < n2; ++j) {
      const double e = x2[j].homogeneous().dot(line1);
      if (e * e > max_sampson2 * (norm1 + norm2[j])) continue;
      const auto depths = RayDepths(Rf1, x2[j].homogeneous(), t);
      if (!depths || (depths->array() < window.lo.array()).any() ||
          (depths->array() > window.hi.array()).any()) {
        continue;
      }
      const float* d2 = descriptors2.ptr<float>(j);
      float score = 0.f;
      for (int k = 0; k < dims; ++k) score += d1[k] * d2[k];
      if (score > best1[i]) {
        second1[i] = best1[i];
        best1[i] = score;
        arg1[i] = j;
      } else if (score > second1[i]) {
        second1[i] = score;
      }
      if (score > best2[j]) {
        best2[j] = score;
        arg2[j] = i;
      }
    }
  }
  const double ratio2 = options.guided_max_ratio * options.guided_max_ratio;
  const double max_d2 = options.guided_max_distance * options.guided_max_distance;
  std::vector<FeatureMatch> matches;
  for (int i = 0; i < n1; ++i) {
    const int j = arg1[i];
    if (j < 0) continue;
    const double dist2_best = std::max(0.0, 2.0 - 2.0 * best1[i]);
    if (dist2_best > max_d2) continue;
    // A lone candidate on the band has no second nearest: the ratio test passes.
    if (second1[i] > -2.f) {
      const double dist2_second = std::max(0.0, 2.0 - 2.0 * second1[i]);
      if (!(dist2_best < ratio2 * dist2_second)) continue;
    }
    if (options.mutual && arg2[j] != i) continue;
    matches.push_back({i, j});
  }
  return matches;
}

}  // namespace

void GuideMatches(const SparseCamera& camera1, const SparseCamera& camera2,
                  const ImageFeatures& features1, const ImageFeatures& features2,
                  const MatchingOptions& options, ImagePairMatches* pair) {
  if (!pair->verified || options.model != VerificationModel::kEssential ||
      options.guided_rounds == 0 ||
      (options.guided_max_inliers > 0 &&
       static_cast<int>(pair->inliers.size()) >= options.guided_max_inliers)) {
    return;
  }
  const std::vector<Eigen::Vector2d> x1 = NormalizePoints(camera1, features1.uv_px);
  const std::vector<Eigen::Vector2d> x2 = NormalizePoints(camera2, features2.uv_px);
  const double focal = 0.25 * (camera1.fx + camera1.fy + camera2.fx + camera2.fy);
  const double max_sampson = options.guided_max_error_px / focal;
  std::vector<FeatureMatch> current = pair->inliers;
  for (int round = 0; round < options.guided_rounds; ++round) {
    // Refit the geometry on the current matches (RANSAC again: the first round's are the
    // verified inliers, a later round's all lie on the band of the previous fit).
    std::vector<Eigen::Vector2d> m1(current.size()), m2(current.size());
    for (std::size_t k = 0; k < current.size(); ++k) {
      m1[k] = x1[current[k].feature1];
      m2[k] = x2[current[k].feature2];
    }
    EssentialOptions eo;
    eo.max_error_px = options.max_error_px;
    eo.focal_px = focal;
    eo.ransac.max_iterations = options.max_ransac_iterations;
    eo.ransac.min_iterations = 50;
    eo.ransac.seed = PairSeed(options, pair->image1, pair->image2) + 1 + round;
    const EssentialResult essential = EstimateEssential(m1, m2, eo);
    if (!essential.success) break;
    const RelativePose pose = RecoverRelativePose(essential.model, m1, m2, essential.inlier_mask);
    if (!pose.success) break;
    std::vector<Eigen::Vector2d> in1, in2;
    for (std::size_t k = 0; k < m1.size(); ++k) {
      if (!essential.inlier_mask[k]) continue;
      in1.push_back(m1[k]);
      in2.push_back(m2[k]);
    }
    const DepthWindow window = MakeDepthWindow(in1, in2, pose.T_2_1, options.guided_depth_margin);
    std::vector<FeatureMatch> guided =
        MatchInEpipolarBand(essential.model, pose.T_2_1, window, x1, x2, features1.descriptors,
                            features2.descriptors, max_sampson * max_sampson, options);
    if (guided.size() <= current.size()) break;
    current = std::move(guided);
  }
  pair->inliers = std::move(current);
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
            GuideMatches(cameras.at(image_camera[i]), cameras.at(image_camera[j]), features[i],
                         features[j], options, &results[k]);
          }
        },
        std::min(threads, last - first));
    if (progress) progress(last, n);
  }
  return results;
}

}  // namespace mavis::recon
