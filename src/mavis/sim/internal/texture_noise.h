#pragma once

// Building blocks of the procedural textures: tileable multi-octave value and gradient noise
// baked into CV_32FC1 images. Every generator draws from the Rng it is given, so a texture is a
// pure function of its seed. All noise is periodic over the image size, so a texture repeated
// across a large surface shows no seam.

#include <opencv2/core/mat.hpp>

#include "mavis/base/rng.h"

namespace mavis::sim::internal {

// One octave of value noise: random values on a periodic lattice with about cell_x_px by
// cell_y_px texels per cell, interpolated with Catmull-Rom splines. Values roughly in [-1, 1].
cv::Mat ValueNoise(int width, int height, double cell_x_px, double cell_y_px, Rng& rng);

// One octave of Perlin gradient noise on a periodic lattice. Values roughly in [-1, 1].
cv::Mat GradientNoise(int width, int height, double cell_px, Rng& rng);

struct FractalNoiseOptions {
  double largest_cell_px = 256.0;  // cell size of the first octave
  double smallest_cell_px = 2.0;   // octaves halve the cell down to this
  double persistence = 0.6;        // amplitude ratio of successive octaves
  double anisotropy = 1.0;         // cell_x / cell_y (wood grain: > 1)
  bool gradient = false;           // gradient instead of value noise
};

// Sum of octaves, normalised to zero mean and unit standard deviation.
cv::Mat FractalNoise(int width, int height, const FractalNoiseOptions& options, Rng& rng);

// Scales a float image to zero mean, unit standard deviation (no-op for a constant image).
void Standardise(cv::Mat& image);

// Combines three float channels in [0, 1] (R, G, B) into a CV_8UC3 BGR image, clamping.
cv::Mat ToBgr8(const cv::Mat& r, const cv::Mat& g, const cv::Mat& b);

// Colour from a base colour (linear RGB in [0, 1]) modulated by a float pattern:
// channel = base * (1 + contrast * pattern).
cv::Mat Tint(const cv::Mat& pattern, double r, double g, double b, double contrast);

}  // namespace mavis::sim::internal
