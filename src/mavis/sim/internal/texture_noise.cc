#include "mavis/sim/internal/texture_noise.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>

#include "mavis/base/errors.h"

namespace mavis::sim::internal {
namespace {

int Wrap(int i, int n) {
  const int m = i % n;
  return m < 0 ? m + n : m;
}

// Catmull-Rom weights for the four lattice values around fractional position t in [0, 1).
void CatmullRom(double t, float w[4]) {
  const double t2 = t * t;
  const double t3 = t2 * t;
  w[0] = static_cast<float>(0.5 * (-t3 + 2.0 * t2 - t));
  w[1] = static_cast<float>(0.5 * (3.0 * t3 - 5.0 * t2 + 2.0));
  w[2] = static_cast<float>(0.5 * (-3.0 * t3 + 4.0 * t2 + t));
  w[3] = static_cast<float>(0.5 * (t3 - t2));
}

// For each output coordinate: the four lattice indices and weights of a periodic lattice of n
// cells over `size` texels.
struct Taps {
  std::vector<int> index;  // 4 per output
  std::vector<float> weight;
};

Taps MakeTaps(int size, int n) {
  Taps taps;
  taps.index.resize(4 * static_cast<size_t>(size));
  taps.weight.resize(4 * static_cast<size_t>(size));
  const double cell = static_cast<double>(size) / n;
  for (int x = 0; x < size; ++x) {
    const double s = (x + 0.5) / cell;
    const int i0 = static_cast<int>(std::floor(s));
    CatmullRom(s - i0, &taps.weight[4 * x]);
    for (int k = 0; k < 4; ++k) taps.index[4 * x + k] = Wrap(i0 - 1 + k, n);
  }
  return taps;
}

int Cells(int size, double cell_px) {
  return std::max(1, static_cast<int>(std::lround(size / std::max(cell_px, 1.0))));
}

float Fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

}  // namespace

cv::Mat ValueNoise(int width, int height, double cell_x_px, double cell_y_px, Rng& rng) {
  MAVIS_CHECK(width > 0 && height > 0);
  const int nx = Cells(width, cell_x_px);
  const int ny = Cells(height, cell_y_px);
  cv::Mat lattice(ny, nx, CV_32F);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) lattice.at<float>(j, i) = static_cast<float>(rng.Uniform(-1, 1));
  }
  // Separable interpolation: rows of the lattice along x first, then along y.
  const Taps tx = MakeTaps(width, nx);
  const Taps ty = MakeTaps(height, ny);
  cv::Mat rows(ny, width, CV_32F);
  for (int j = 0; j < ny; ++j) {
    const float* l = lattice.ptr<float>(j);
    float* out = rows.ptr<float>(j);
    for (int x = 0; x < width; ++x) {
      const int* idx = &tx.index[4 * x];
      const float* w = &tx.weight[4 * x];
      out[x] = w[0] * l[idx[0]] + w[1] * l[idx[1]] + w[2] * l[idx[2]] + w[3] * l[idx[3]];
    }
  }
  cv::Mat result(height, width, CV_32F);
  for (int y = 0; y < height; ++y) {
    const int* idx = &ty.index[4 * y];
    const float* w = &ty.weight[4 * y];
    const float* r0 = rows.ptr<float>(idx[0]);
    const float* r1 = rows.ptr<float>(idx[1]);
    const float* r2 = rows.ptr<float>(idx[2]);
    const float* r3 = rows.ptr<float>(idx[3]);
    float* out = result.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      out[x] = w[0] * r0[x] + w[1] * r1[x] + w[2] * r2[x] + w[3] * r3[x];
    }
  }
  return result;
}

cv::Mat GradientNoise(int width, int height, double cell_px, Rng& rng) {
  MAVIS_CHECK(width > 0 && height > 0);
  const int nx = Cells(width, cell_px);
  const int ny = Cells(height, cell_px);
  std::vector<float> gx(static_cast<size_t>(nx) * ny);
  std::vector<float> gy(gx.size());
  for (size_t k = 0; k < gx.size(); ++k) {
    const double a = rng.Uniform(0.0, 2.0 * std::numbers::pi);
    gx[k] = static_cast<float>(std::cos(a));
    gy[k] = static_cast<float>(std::sin(a));
  }
  const float sx = static_cast<float>(nx) / width;
  const float sy = static_cast<float>(ny) / height;
  cv::Mat result(height, width, CV_32F);
  for (int y = 0; y < height; ++y) {
    const float fy = (y + 0.5f) * sy;
    const int j0 = static_cast<int>(fy);
    const float ty = fy - j0;
    const int ja = j0 % ny;
    const int jb = (j0 + 1) % ny;
    const float v = Fade(ty);
    float* out = result.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      const float fx = (x + 0.5f) * sx;
      const int i0 = static_cast<int>(fx);
      const float tx = fx - i0;
      const int ia = i0 % nx;
      const int ib = (i0 + 1) % nx;
      const auto dot = [&](int i, int j, float dx, float dy) {
        const size_t k = static_cast<size_t>(j) * nx + i;
        return gx[k] * dx + gy[k] * dy;
      };
      const float u = Fade(tx);
      const float n00 = dot(ia, ja, tx, ty);
      const float n10 = dot(ib, ja, tx - 1.0f, ty);
      const float n01 = dot(ia, jb, tx, ty - 1.0f);
      const float n11 = dot(ib, jb, tx - 1.0f, ty - 1.0f);
      const float a = n00 + u * (n10 - n00);
      const float b = n01 + u * (n11 - n01);
      out[x] = 1.4f * (a + v * (b - a));
    }
  }
  return result;
}

cv::Mat FractalNoise(int width, int height, const FractalNoiseOptions& options, Rng& rng) {
  MAVIS_CHECK(options.largest_cell_px >= options.smallest_cell_px && options.smallest_cell_px > 0);
  cv::Mat sum = cv::Mat::zeros(height, width, CV_32F);
  double amplitude = 1.0;
  for (double cell = options.largest_cell_px; cell >= options.smallest_cell_px * 0.999;
       cell *= 0.5) {
    cv::Mat octave = options.gradient
                         ? GradientNoise(width, height, cell, rng)
                         : ValueNoise(width, height, cell * std::sqrt(options.anisotropy),
                                      cell / std::sqrt(options.anisotropy), rng);
    cv::scaleAdd(octave, amplitude, sum, sum);
    amplitude *= options.persistence;
  }
  Standardise(sum);
  return sum;
}

void Standardise(cv::Mat& image) {
  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(image, mean, stddev);
  if (stddev[0] <= 1e-12) {
    image.setTo(0.0);
    return;
  }
  image.convertTo(image, CV_32F, 1.0 / stddev[0], -mean[0] / stddev[0]);
}

cv::Mat ToBgr8(const cv::Mat& r, const cv::Mat& g, const cv::Mat& b) {
  cv::Mat channels[3];
  b.convertTo(channels[0], CV_8U, 255.0);
  g.convertTo(channels[1], CV_8U, 255.0);
  r.convertTo(channels[2], CV_8U, 255.0);
  cv::Mat bgr;
  cv::merge(channels, 3, bgr);
  return bgr;
}

cv::Mat Tint(const cv::Mat& pattern, double r, double g, double b, double contrast) {
  cv::Mat m;
  pattern.convertTo(m, CV_32F, contrast, 1.0);
  return ToBgr8(m * r, m * g, m * b);
}

}  // namespace mavis::sim::internal
