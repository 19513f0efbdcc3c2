#pragma once

// Images for the feature tests: seeded band-limited random textures and their sub-pixel shifts.

#include <cmath>
#include <complex>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/rng.h"

namespace mavis::features::testing {

// Random values every cell_px pixels, cubic-upsampled and lightly blurred, in [20, 235].
inline cv::Mat RandomTexture(int width, int height, std::uint64_t seed, int cell_px = 4) {
  Rng rng(seed);
  const int cols = width / cell_px + 4;
  const int rows = height / cell_px + 4;
  cv::Mat coarse(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) coarse.at<float>(r, c) = static_cast<float>(rng.Uniform());
  }
  cv::Mat fine;
  cv::resize(coarse, fine, cv::Size(cols * cell_px, rows * cell_px), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 0.7);
  cv::Mat crop = fine(cv::Rect(2 * cell_px, 2 * cell_px, width, height)).clone();
  cv::normalize(crop, crop, 20.0, 235.0, cv::NORM_MINMAX);
  cv::Mat out;
  crop.convertTo(out, CV_8U);
  return out;
}

// A smooth random image known in closed form (60 plane waves of 0.02-0.15 cycles/px), drawn
// displaced by (du, dv): out(u + du, v + dv) = out_0(u, v) exactly, up to 8-bit rounding.
// (Interpolated warps are not exact: cv::warpAffine quantises sub-pixel positions to 1/32 px
// and its cubic kernel shifts the phase of fine texture by a few hundredths of a pixel.)
inline cv::Mat WaveTexture(int width, int height, std::uint64_t seed, double du = 0.0,
                           double dv = 0.0) {
  Rng rng(seed);
  constexpr int kWaves = 60;
  double fx[kWaves], fy[kWaves], phase[kWaves];
  for (int k = 0; k < kWaves; ++k) {
    const double f = rng.Uniform(0.02, 0.15);
    const double angle = rng.Uniform(0.0, 2.0 * CV_PI);
    fx[k] = 2.0 * CV_PI * f * std::cos(angle);
    fy[k] = 2.0 * CV_PI * f * std::sin(angle);
    phase[k] = rng.Uniform(0.0, 2.0 * CV_PI);
  }
  // cos(a u + b v + p) = Re(exp(i (a u + p)) exp(i b v)): per-wave rows and columns.
  std::vector<std::complex<double>> eu(kWaves * width), ev(kWaves * height);
  for (int k = 0; k < kWaves; ++k) {
    for (int u = 0; u < width; ++u)
      eu[k * width + u] = std::polar(7.0, fx[k] * (u - du) + phase[k]);
    for (int v = 0; v < height; ++v) ev[k * height + v] = std::polar(1.0, fy[k] * (v - dv));
  }
  cv::Mat out(height, width, CV_8UC1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      double value = 128.0;
      for (int k = 0; k < kWaves; ++k) value += (eu[k * width + u] * ev[k * height + v]).real();
      out.at<unsigned char>(v, u) = cv::saturate_cast<unsigned char>(value);
    }
  }
  return out;
}

// `image` moved by (du, dv) pixels: out(u + du, v + dv) = image(u, v) (cubic interpolation).
inline cv::Mat Shifted(const cv::Mat& image, double du, double dv) {
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, du, 0, 1, dv);
  cv::Mat out;
  cv::warpAffine(image, out, M, image.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT_101);
  return out;
}

// A texture with structure at several scales (cells of 3 to 40 px, added), for detectors and
// descriptors that must survive a change of scale; in [10, 245].
inline cv::Mat MultiScaleTexture(int width, int height, std::uint64_t seed) {
  cv::Mat sum = cv::Mat::zeros(height, width, CV_32F);
  const int cells[] = {3, 7, 15, 40};
  const double weights[] = {0.6, 1.0, 1.0, 0.8};
  for (int k = 0; k < 4; ++k) {
    cv::Mat t;
    RandomTexture(width, height, seed * 17 + k, cells[k]).convertTo(t, CV_32F);
    sum += weights[k] * t;
  }
  cv::normalize(sum, sum, 10.0, 245.0, cv::NORM_MINMAX);
  cv::Mat out;
  sum.convertTo(out, CV_8U);
  return out;
}

// The similarity (2x3) that rotates by angle_rad and scales by `scale` about the image centre.
inline cv::Mat SimilarityAboutCentre(const cv::Size& size, double angle_rad, double scale) {
  const cv::Point2f centre(0.5f * (size.width - 1), 0.5f * (size.height - 1));
  // getRotationMatrix2D turns counter-clockwise on screen for positive degrees (v down).
  return cv::getRotationMatrix2D(centre, -angle_rad * 180.0 / CV_PI, scale);
}

inline cv::Mat Warped(const cv::Mat& image, const cv::Mat& M) {
  cv::Mat out;
  cv::warpAffine(image, out, M, image.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

inline Eigen::Vector2d Apply(const cv::Mat& M, const Eigen::Vector2d& p) {
  return Eigen::Vector2d(
      M.at<double>(0, 0) * p.x() + M.at<double>(0, 1) * p.y() + M.at<double>(0, 2),
      M.at<double>(1, 0) * p.x() + M.at<double>(1, 1) * p.y() + M.at<double>(1, 2));
}

}  // namespace mavis::features::testing
