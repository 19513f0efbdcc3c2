#include "mavis/slam/internal/rotation_aligner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::slam::internal {
namespace {

// Grey levels in the images are 0-255; residuals beyond this are down-weighted (occlusion,
// pixels that enter the view).
constexpr double kHuberGrey = 20.0;
// A guess must leave at least this share of the image overlapping to be compared: with little
// overlap any rotation fits.
constexpr double kMinOverlap = 0.3;
// The grid of starts around each guess: pitch and yaw offsets of -20..20 deg in 10 deg steps.
constexpr int kGridSteps = 2;
constexpr double kGridStepRad = 10.0 * std::numbers::pi / 180.0;
// And roll offsets of -20, 0 and 20 deg (the roll of a shaken camera reaches 20 deg a frame).
constexpr double kRollStepRad = 20.0 * std::numbers::pi / 180.0;
constexpr std::size_t kRefinedStarts = 3;
// Below this grey-level standard deviation an image has nothing to align (black or blank).
constexpr double kMinStdDev = 2.0;

float Bilinear(const cv::Mat& m, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  const float ax = static_cast<float>(x - x0);
  const float ay = static_cast<float>(y - y0);
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  return (1.0f - ay) * ((1.0f - ax) * r0[x0] + ax * r0[x0 + 1]) +
         ay * ((1.0f - ax) * r1[x0] + ax * r1[x0 + 1]);
}

cv::Mat ZeroMean(const cv::Mat& m) {
  cv::Mat out;
  m.convertTo(out, CV_32F);
  out -= cv::mean(out)[0];
  return out;
}

}  // namespace

RotationAligner::RotationAligner(const CameraModel* camera, int width_px) : width_px_(width_px) {
  MAVIS_CHECK(camera != nullptr && width_px >= 16, "RotationAligner needs a camera and >= 16 px");
  const CameraParameters p = camera->parameters();
  MAVIS_CHECK(p.intrinsics.size() >= 4, "RotationAligner needs fu, fv, cu, cv");
  fx_ = p.intrinsics[0];
  fy_ = p.intrinsics[1];
  cx_ = p.intrinsics[2];
  cy_ = p.intrinsics[3];
  shrink_ = static_cast<double>(width_px) / camera->width();
}

SmallImage RotationAligner::Shrink(const cv::Mat& image) const {
  SmallImage out;
  const int height = std::max(8, static_cast<int>(std::lround(image.rows * shrink_)));
  cv::Mat small, blurred;
  cv::resize(image, small, cv::Size(width_px_, height), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(small, blurred, cv::Size(0, 0), 0.75);
  out.fine = ZeroMean(blurred);
  cv::Mat half;
  cv::resize(blurred, half, cv::Size(width_px_ / 2, height / 2), 0, 0, cv::INTER_AREA);
  out.coarse = ZeroMean(half);
  cv::Sobel(out.fine, out.fine_gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(out.fine, out.fine_gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  cv::Sobel(out.coarse, out.coarse_gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(out.coarse, out.coarse_gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(out.fine, mean, stddev);
  out.usable = stddev[0] >= kMinStdDev;
  return out;
}

Eigen::Matrix3d RotationAligner::Homography(const SO3d& R_cur_prev) const {
  Eigen::Matrix3d K;
  K << fx_, 0.0, cx_, 0.0, fy_, cy_, 0.0, 0.0, 1.0;
  return K * R_cur_prev.matrix() * K.inverse();
}

double RotationAligner::Refine(const cv::Mat& prev, const cv::Mat& gx, const cv::Mat& gy,
                               const cv::Mat& cur, double scale, int iterations, SO3d* R_cur_prev,
                               int* num_pixels) const {
  // Pinhole of this size: pixel centres scale about -0.5 (OpenCV convention).
  const double s = scale;
  const double fx = fx_ * s, fy = fy_ * s;
  const double cx = (cx_ + 0.5) * s - 0.5, cy = (cy_ + 0.5) * s - 0.5;
  const int w = cur.cols, h = cur.rows;
  const int min_pixels = static_cast<int>(kMinOverlap * w * h);
  SO3d R_prev_cur = R_cur_prev->inverse();
  double rms = std::numeric_limits<double>::infinity();
  int used = 0;
  for (int it = 0; it <= iterations; ++it) {
    const Eigen::Matrix3d R = R_prev_cur.matrix();
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double sum_sq = 0.0;
    used = 0;
    const Eigen::Vector3d r_u = R.col(0) / fx;  // the ray's change per pixel along a row
    for (int v = 1; v < h - 1; ++v) {
      const float* cur_row = cur.ptr<float>(v);
      // The ray of pixel (u, v) is R (x, y, 1): along a row it moves by r_u per pixel.
      const Eigen::Vector3d r_row = R.col(1) * ((v - cy) / fy) + R.col(2) - r_u * cx;
      for (int u = 1; u < w - 1; ++u) {
        const Eigen::Vector3d r = r_row + r_u * static_cast<double>(u);
        if (r.z() < 0.2) continue;
        const double iz = 1.0 / r.z();
        const double up = fx * r.x() * iz + cx;
        const double vp = fy * r.y() * iz + cy;
        if (up < 1.0 || vp < 1.0 || up >= w - 2.0 || vp >= h - 2.0) continue;
        const double e = Bilinear(prev, up, vp) - cur_row[u];
        sum_sq += e * e;
        ++used;
        if (it == iterations) continue;  // the last pass only measures
        const Eigen::RowVector2d g(Bilinear(gx, up, vp), Bilinear(gy, up, vp));
        Eigen::Matrix<double, 2, 3> J_proj;
        J_proj << fx * iz, 0.0, -fx * r.x() * iz * iz, 0.0, fy * iz, -fy * r.y() * iz * iz;
        // r' = Exp(d) r = r - [r]x d to first order.
        const Eigen::RowVector3d J = -(g * J_proj) * SO3d::Hat(r);
        const double weight = std::abs(e) <= kHuberGrey ? 1.0 : kHuberGrey / std::abs(e);
        H.noalias() += weight * J.transpose() * J;
        b.noalias() += weight * J.transpose() * e;
      }
    }
    if (used < min_pixels) {
      rms = std::numeric_limits<double>::infinity();
      break;
    }
    rms = std::sqrt(sum_sq / used);
    if (it == iterations) break;
    H.diagonal() *= 1.0 + 1e-3;
    const Eigen::Vector3d delta = -H.ldlt().solve(b);
    if (!delta.allFinite()) break;
    R_prev_cur = SO3d::Exp(delta) * R_prev_cur;
    if (delta.norm() < 1e-5) {
      // Converged: measure once more at the final rotation.
      it = iterations - 1;
    }
  }
  *R_cur_prev = R_prev_cur.inverse();
  *num_pixels = used;
  return rms;
}

RotationAlignment RotationAligner::Align(const SmallImage& prev, const SmallImage& cur,
                                         std::span<const SO3d> guesses) const {
  RotationAlignment best;
  if (!prev.usable || !cur.usable || guesses.empty()) return best;
  const double coarse_scale = shrink_ * static_cast<double>(cur.coarse.cols) / cur.fine.cols;
  // Gauss-Newton on blurred images converges from ~15 deg away; a swing of 20-30 deg is found
  // by first comparing the cost on a grid of pitch and yaw offsets around each guess at the
  // coarse size (a few hundred pixels each), then refining the best few.
  std::vector<std::pair<double, SO3d>> starts;
  for (const SO3d& guess : guesses) {
    for (int i = -kGridSteps; i <= kGridSteps; ++i) {
      for (int j = -kGridSteps; j <= kGridSteps; ++j) {
        for (int k = -1; k <= 1; ++k) {
          SO3d R =
              SO3d::Exp(Eigen::Vector3d(i * kGridStepRad, j * kGridStepRad, k * kRollStepRad)) *
              guess;
          int n = 0;
          const double rms = Refine(prev.coarse, prev.coarse_gx, prev.coarse_gy, cur.coarse,
                                    coarse_scale, 0, &R, &n);
          if (std::isfinite(rms)) starts.emplace_back(rms, R);
        }
      }
    }
  }
  std::sort(starts.begin(), starts.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  if (starts.size() > kRefinedStarts) starts.resize(kRefinedStarts);
  double best_coarse = std::numeric_limits<double>::infinity();
  SO3d start;
  for (auto& [cost, R] : starts) {
    int n = 0;
    const double rms =
        Refine(prev.coarse, prev.coarse_gx, prev.coarse_gy, cur.coarse, coarse_scale, 10, &R, &n);
    if (rms < best_coarse) {
      best_coarse = rms;
      start = R;
    }
  }
  if (!std::isfinite(best_coarse)) return best;
  SO3d R = start;
  int n = 0;
  best.rms_start = Refine(prev.fine, prev.fine_gx, prev.fine_gy, cur.fine, shrink_, 0, &R, &n);
  R = start;
  best.rms = Refine(prev.fine, prev.fine_gx, prev.fine_gy, cur.fine, shrink_, 8, &R, &n);
  if (!std::isfinite(best.rms)) return best;
  best.R_cur_prev = R;
  best.num_pixels = n;
  best.ok = true;
  return best;
}

}  // namespace mavis::slam::internal
