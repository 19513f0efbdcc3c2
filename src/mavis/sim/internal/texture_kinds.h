#pragma once

// The generators behind BakeProceduralTexture, one per TextureKind. Each takes the texture size,
// its physical scale and a seeded Rng and returns a BGR CV_8UC3 image.

#include <opencv2/core/mat.hpp>

#include "mavis/base/rng.h"

namespace mavis::sim::internal {

struct TextureCanvas {
  int width_px = 0;
  int height_px = 0;
  double texels_per_metre = 0.0;
  // Metres to texels, never below `min_px`.
  double Px(double metres, double min_px = 1.0) const;
};

cv::Mat BakeNoiseTexture(const TextureCanvas& canvas, Rng& rng);
cv::Mat BakeBrickTexture(const TextureCanvas& canvas, Rng& rng);
cv::Mat BakeWoodTexture(const TextureCanvas& canvas, Rng& rng);
cv::Mat BakeCarpetTexture(const TextureCanvas& canvas, Rng& rng);
cv::Mat BakeTilesTexture(const TextureCanvas& canvas, Rng& rng);
cv::Mat BakePosterTexture(const TextureCanvas& canvas, Rng& rng);
cv::Mat BakeGrassTexture(const TextureCanvas& canvas, Rng& rng);
cv::Mat BakeAsphaltTexture(const TextureCanvas& canvas, Rng& rng);
cv::Mat BakePlainTexture(const TextureCanvas& canvas, Rng& rng);

}  // namespace mavis::sim::internal
