#include "mavis/sim/internal/texture_kinds.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/sim/internal/texture_noise.h"

namespace mavis::sim::internal {
namespace {

using Rgb = std::array<float, 3>;

// Detail noise shared by every kind: octaves from `largest_px` down to two texels, so there is
// structure at every scale the texture is seen at (mip level by mip level).
cv::Mat Detail(const TextureCanvas& c, double largest_px, Rng& rng, double persistence = 0.7) {
  FractalNoiseOptions o;
  o.largest_cell_px = std::max(2.0, largest_px);
  o.smallest_cell_px = 2.0;
  o.persistence = persistence;
  return FractalNoise(c.width_px, c.height_px, o, rng);
}

Rgb Jitter(const Rgb& base, double brightness, double hue, Rng& rng) {
  const double b = rng.Uniform(1.0 - brightness, 1.0 + brightness);
  Rgb out;
  for (int k = 0; k < 3; ++k) {
    out[k] = static_cast<float>(base[k] * b * rng.Uniform(1.0 - hue, 1.0 + hue));
  }
  return out;
}

// Writes colour * shade into the BGR float planes at (x, y).
struct Planes {
  cv::Mat r, g, b;
  Planes(int w, int h) : r(h, w, CV_32F), g(h, w, CV_32F), b(h, w, CV_32F) {}
  void Set(int x, int y, const Rgb& c, float shade) {
    r.at<float>(y, x) = c[0] * shade;
    g.at<float>(y, x) = c[1] * shade;
    b.at<float>(y, x) = c[2] * shade;
  }
  cv::Mat Bgr() const { return ToBgr8(r, g, b); }
};

float Clamp01(float v) { return std::clamp(v, 0.0f, 1.0f); }

}  // namespace

double TextureCanvas::Px(double metres, double min_px) const {
  return std::max(min_px, metres * texels_per_metre);
}

cv::Mat BakeNoiseTexture(const TextureCanvas& c, Rng& rng) {
  const int w = c.width_px;
  const int h = c.height_px;
  const double largest = std::min(w, h) / 4.0;
  const cv::Mat value = Detail(c, largest, rng, 0.85);
  FractalNoiseOptions go;
  go.largest_cell_px = std::max(4.0, largest / 2.0);
  go.smallest_cell_px = 4.0;
  go.gradient = true;
  const cv::Mat gradient = FractalNoise(w, h, go, rng);
  const cv::Mat mix = ValueNoise(w, h, largest, largest, rng);
  const Rgb c1 = Jitter({0.75f, 0.62f, 0.45f}, 0.15, 0.25, rng);
  const Rgb c2 = Jitter({0.30f, 0.38f, 0.50f}, 0.15, 0.25, rng);
  Planes out(w, h);
  for (int y = 0; y < h; ++y) {
    const float* v = value.ptr<float>(y);
    const float* g = gradient.ptr<float>(y);
    const float* m = mix.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const float t = Clamp01(0.5f + 0.35f * g[x] + 0.3f * m[x]);
      const Rgb col = {c1[0] + t * (c2[0] - c1[0]), c1[1] + t * (c2[1] - c1[1]),
                       c1[2] + t * (c2[2] - c1[2])};
      out.Set(x, y, col, 1.0f + 0.4f * v[x]);
    }
  }
  return out.Bgr();
}

cv::Mat BakeBrickTexture(const TextureCanvas& c, Rng& rng) {
  const int w = c.width_px;
  const int h = c.height_px;
  const double mortar = c.Px(0.010, 1.0);
  const double brick_h = c.Px(0.065, 3.0) + mortar;
  const double brick_w = c.Px(0.215, 6.0) + mortar;
  const int rows = static_cast<int>(std::ceil(h / brick_h)) + 1;
  const int cols = static_cast<int>(std::ceil(w / brick_w)) + 2;
  std::vector<double> offset(rows);
  std::vector<Rgb> colour(static_cast<size_t>(rows) * cols);
  const Rgb base = Jitter({0.62f, 0.30f, 0.20f}, 0.1, 0.1, rng);
  for (int r = 0; r < rows; ++r) {
    offset[r] = (r % 2) * 0.5 * brick_w + rng.Uniform(-0.12, 0.12) * brick_w;
    for (int k = 0; k < cols; ++k) colour[r * cols + k] = Jitter(base, 0.25, 0.12, rng);
  }
  const cv::Mat fine = Detail(c, brick_h, rng, 0.75);
  const cv::Mat dirt = Detail(c, std::min(w, h) / 3.0, rng, 0.6);
  const Rgb mortar_colour = Jitter({0.72f, 0.70f, 0.66f}, 0.05, 0.03, rng);
  Planes out(w, h);
  for (int y = 0; y < h; ++y) {
    const int r = static_cast<int>(y / brick_h);
    const double ly = y - r * brick_h;
    const float* f = fine.ptr<float>(y);
    const float* d = dirt.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const double sx = x + offset[r];
      const int k = static_cast<int>(sx / brick_w);
      const double lx = sx - k * brick_w;
      const float shade = 1.0f + 0.10f * f[x] + 0.12f * d[x];
      if (lx < mortar || ly < mortar) {
        out.Set(x, y, mortar_colour, shade);
      } else {
        out.Set(x, y, colour[r * cols + std::min(k, cols - 1)], shade);
      }
    }
  }
  return out.Bgr();
}

cv::Mat BakeWoodTexture(const TextureCanvas& c, Rng& rng) {
  const int w = c.width_px;
  const int h = c.height_px;
  const double plank_w = c.Px(0.14, 8.0);
  const double gap = c.Px(0.002, 1.0);
  const int rows = static_cast<int>(std::ceil(h / plank_w)) + 1;
  // Each plank row is split into planks of random length with staggered joints.
  struct Plank {
    double start;
    Rgb colour;
    float phase;
  };
  std::vector<std::vector<Plank>> planks(rows);
  const Rgb base = Jitter({0.62f, 0.43f, 0.26f}, 0.1, 0.08, rng);
  for (int r = 0; r < rows; ++r) {
    double x = -rng.Uniform(0.0, c.Px(1.5));
    while (x < w) {
      planks[r].push_back({x, Jitter(base, 0.22, 0.08, rng), static_cast<float>(rng.Uniform())});
      x += c.Px(rng.Uniform(0.7, 2.0), 16.0);
    }
  }
  FractalNoiseOptions grain_options;
  grain_options.largest_cell_px = plank_w;
  grain_options.smallest_cell_px = 2.0;
  grain_options.anisotropy = 10.0;
  const cv::Mat grain = FractalNoise(w, h, grain_options, rng);
  grain_options.largest_cell_px = plank_w / 4.0;
  grain_options.persistence = 0.8;
  const cv::Mat fibre = FractalNoise(w, h, grain_options, rng);
  const cv::Mat fine = Detail(c, plank_w / 2.0, rng, 0.7);
  Planes out(w, h);
  const Rgb gap_colour = {0.16f, 0.11f, 0.07f};
  for (int y = 0; y < h; ++y) {
    const int r = static_cast<int>(y / plank_w);
    const double ly = y - r * plank_w;
    const float* g = grain.ptr<float>(y);
    const float* fb = fibre.ptr<float>(y);
    const float* fn = fine.ptr<float>(y);
    size_t k = 0;
    for (int x = 0; x < w; ++x) {
      while (k + 1 < planks[r].size() && planks[r][k + 1].start <= x) ++k;
      const Plank& p = planks[r][k];
      const float shade = 1.0f + 0.06f * fn[x];
      if (ly < gap || x - p.start < gap) {
        out.Set(x, y, gap_colour, shade);
        continue;
      }
      // Growth rings cut at a shallow angle: stripes along the plank bent by the grain noise.
      const float rings =
          std::sin(static_cast<float>(2.0 * std::numbers::pi) *
                   (static_cast<float>(ly / plank_w) * 3.0f + p.phase + 0.6f * g[x]));
      out.Set(x, y, p.colour, shade + 0.14f * rings + 0.12f * fb[x]);
    }
  }
  return out.Bgr();
}

cv::Mat BakeCarpetTexture(const TextureCanvas& c, Rng& rng) {
  const int w = c.width_px;
  const int h = c.height_px;
  const cv::Mat fibres = ValueNoise(w, h, 1.3, 1.3, rng);
  const cv::Mat mid = Detail(c, c.Px(0.15, 8.0), rng, 0.7);
  const cv::Mat blotch = ValueNoise(w, h, c.Px(0.6, 16.0), c.Px(0.6, 16.0), rng);
  const Rgb base = Jitter(std::array<Rgb, 3>{Rgb{0.35f, 0.40f, 0.55f}, Rgb{0.55f, 0.30f, 0.28f},
                                             Rgb{0.50f, 0.48f, 0.42f}}[rng.UniformInt(0, 2)],
                          0.1, 0.1, rng);
  const double period = c.Px(0.35, 12.0);
  const double line = c.Px(0.012, 1.0);
  Planes out(w, h);
  for (int y = 0; y < h; ++y) {
    const float* f = fibres.ptr<float>(y);
    const float* m = mid.ptr<float>(y);
    const float* b = blotch.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const double a = std::fmod(x + y + 1e6 * period, period);
      const double d = std::fmod(x - y + 1e6 * period, period);
      const bool on_line = a < line || d < line;
      const float shade =
          1.0f + 0.22f * f[x] + 0.18f * m[x] + 0.15f * b[x] - (on_line ? 0.2f : 0.0f);
      out.Set(x, y, base, shade);
    }
  }
  return out.Bgr();
}

cv::Mat BakeTilesTexture(const TextureCanvas& c, Rng& rng) {
  const int w = c.width_px;
  const int h = c.height_px;
  const double tile = c.Px(0.30, 8.0);
  const double grout = c.Px(0.004, 1.0);
  const int nx = static_cast<int>(std::ceil(w / tile));
  const int ny = static_cast<int>(std::ceil(h / tile));
  const std::array<Rgb, 3> palette = {Jitter({0.82f, 0.80f, 0.74f}, 0.05, 0.05, rng),
                                      Jitter({0.45f, 0.50f, 0.55f}, 0.1, 0.1, rng),
                                      Jitter({0.70f, 0.55f, 0.42f}, 0.1, 0.1, rng)};
  std::vector<Rgb> colour(static_cast<size_t>(nx) * ny);
  for (Rgb& col : colour) col = Jitter(palette[rng.UniformInt(0, 2)], 0.08, 0.03, rng);
  FractalNoiseOptions vein_options;
  vein_options.largest_cell_px = tile;
  vein_options.smallest_cell_px = 4.0;
  vein_options.gradient = true;
  const cv::Mat veins = FractalNoise(w, h, vein_options, rng);
  const cv::Mat fine = Detail(c, tile / 4.0, rng, 0.75);
  const cv::Mat stains = ValueNoise(w, h, c.Px(0.8, 16.0), c.Px(0.8, 16.0), rng);
  const Rgb grout_colour = {0.35f, 0.34f, 0.32f};
  Planes out(w, h);
  for (int y = 0; y < h; ++y) {
    const int ty = static_cast<int>(y / tile);
    const double ly = y - ty * tile;
    const float* v = veins.ptr<float>(y);
    const float* f = fine.ptr<float>(y);
    const float* s = stains.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const int tx = static_cast<int>(x / tile);
      const double lx = x - tx * tile;
      const float shade = 1.0f + 0.08f * f[x] + 0.08f * s[x];
      if (lx < grout || ly < grout) {
        out.Set(x, y, grout_colour, shade);
      } else {
        // Marble veins: dark where the gradient noise crosses zero.
        const float vein = std::exp(-std::abs(v[x]) * 5.0f);
        out.Set(x, y, colour[ty * nx + tx], shade - 0.35f * vein);
      }
    }
  }
  return out.Bgr();
}

cv::Mat BakePosterTexture(const TextureCanvas& c, Rng& rng) {
  const int w = c.width_px;
  const int h = c.height_px;
  const double s = std::min(w, h);
  const auto colour = [&rng](double lo, double hi) {
    return cv::Scalar(rng.Uniform(lo, hi), rng.Uniform(lo, hi), rng.Uniform(lo, hi));
  };
  cv::Mat img(h, w, CV_8UC3, colour(215, 245));
  // "Photos": rectangles of colourful multi-scale noise.
  const int photos = static_cast<int>(rng.UniformInt(1, 2));
  for (int i = 0; i < photos; ++i) {
    const int pw = std::max(8, static_cast<int>(w * rng.Uniform(0.25, 0.45)));
    const int ph = std::max(8, static_cast<int>(h * rng.Uniform(0.25, 0.45)));
    const TextureCanvas pc{pw, ph, c.texels_per_metre};
    const cv::Mat photo = BakeNoiseTexture(pc, rng);
    const int x0 = static_cast<int>(rng.Uniform(0, w - pw));
    const int y0 = static_cast<int>(rng.Uniform(0, h - ph));
    photo.copyTo(img(cv::Rect(x0, y0, pw, ph)));
  }
  // Shapes from large to small (log-uniform sizes): corners of every size.
  const int num_shapes = static_cast<int>(rng.UniformInt(20, 40));
  for (int i = 0; i < num_shapes; ++i) {
    const double size = s * std::exp(rng.Uniform(std::log(0.015), std::log(0.3)));
    const cv::Point centre(static_cast<int>(rng.Uniform(0, w)),
                           static_cast<int>(rng.Uniform(0, h)));
    const cv::Scalar col = colour(20, 235);
    switch (rng.UniformInt(0, 2)) {
      case 0: {
        const cv::Point d(static_cast<int>(size * rng.Uniform(0.4, 1.0)),
                          static_cast<int>(size * rng.Uniform(0.4, 1.0)));
        cv::rectangle(img, centre - d, centre + d, col, cv::FILLED, cv::LINE_AA);
        break;
      }
      case 1:
        cv::circle(img, centre, static_cast<int>(size * 0.7), col, cv::FILLED, cv::LINE_AA);
        break;
      default: {
        std::vector<cv::Point> tri;
        for (int k = 0; k < 3; ++k) {
          tri.emplace_back(centre.x + static_cast<int>(rng.Uniform(-size, size)),
                           centre.y + static_cast<int>(rng.Uniform(-size, size)));
        }
        cv::fillConvexPoly(img, tri, col, cv::LINE_AA);
      }
    }
  }
  // Text-like blobs: a title line and paragraphs of "words".
  const auto text_block = [&](double x0, double y0, double x1, double y1, double line_h) {
    const cv::Scalar ink = colour(0, 70);
    for (double y = y0; y + line_h < y1; y += 1.8 * line_h) {
      double x = x0;
      while (true) {
        const double word = line_h * rng.Uniform(1.0, 6.0);
        if (x + word > x1) break;
        cv::rectangle(img, cv::Point2d(x, y), cv::Point2d(x + word, y + line_h), ink, cv::FILLED,
                      cv::LINE_AA);
        x += word + line_h * rng.Uniform(0.6, 1.2);
      }
    }
  };
  text_block(0.08 * w, 0.05 * h, 0.92 * w, 0.05 * h + 0.09 * s, std::max(3.0, 0.045 * s));
  const int blocks = static_cast<int>(rng.UniformInt(4, 7));
  for (int b = 0; b < blocks; ++b) {
    const double x0 = rng.Uniform(0.05, 0.5) * w;
    const double y0 = rng.Uniform(0.2, 0.75) * h;
    text_block(x0, y0, std::min(0.95 * w, x0 + rng.Uniform(0.3, 0.6) * w),
               std::min(0.95 * h, y0 + rng.Uniform(0.1, 0.3) * h), std::max(2.0, 0.012 * s));
  }
  // Paper grain and printing noise keep flat areas from being featureless.
  const cv::Mat grain = Detail(c, s / 32.0, rng, 0.8);
  cv::Mat shade;
  grain.convertTo(shade, CV_32F, 0.08, 1.0);
  cv::Mat f;
  img.convertTo(f, CV_32FC3);
  cv::Mat shade3;
  cv::merge(std::vector<cv::Mat>{shade, shade, shade}, shade3);
  cv::multiply(f, shade3, f);
  f.convertTo(img, CV_8UC3);
  return img;
}

cv::Mat BakeGrassTexture(const TextureCanvas& c, Rng& rng) {
  const int w = c.width_px;
  const int h = c.height_px;
  const cv::Mat large = Detail(c, std::min(w, h) / 4.0, rng, 0.65);
  const cv::Mat soil = ValueNoise(w, h, c.Px(1.5, 32.0), c.Px(1.5, 32.0), rng);
  const Rgb green = Jitter({0.28f, 0.46f, 0.16f}, 0.1, 0.08, rng);
  const Rgb brown = Jitter({0.42f, 0.33f, 0.22f}, 0.1, 0.05, rng);
  Planes base(w, h);
  for (int y = 0; y < h; ++y) {
    const float* l = large.ptr<float>(y);
    const float* s = soil.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const float t = Clamp01((s[x] - 0.35f) * 4.0f);
      const Rgb col = {green[0] + t * (brown[0] - green[0]), green[1] + t * (brown[1] - green[1]),
                       green[2] + t * (brown[2] - green[2])};
      base.Set(x, y, col, 1.0f + 0.25f * l[x]);
    }
  }
  cv::Mat img = base.Bgr();
  // Blades: short strokes in many shades, dense enough to cover the soil between patches.
  const int blades = w * h / 14;
  const double len_px = std::max(3.0, c.Px(0.03));
  for (int i = 0; i < blades; ++i) {
    const cv::Point2d p(rng.Uniform(0, w), rng.Uniform(0, h));
    const double a = rng.Uniform(0.0, std::numbers::pi);
    const double len = len_px * rng.Uniform(0.4, 1.0);
    const double k = rng.Uniform(0.5, 1.5);
    const cv::Scalar col(255 * green[2] * k * 0.8, 255 * green[1] * k, 255 * green[0] * k);
    cv::line(img, p, p + len * cv::Point2d(std::cos(a), std::sin(a)), col, 1, cv::LINE_8);
  }
  return img;
}

cv::Mat BakeAsphaltTexture(const TextureCanvas& c, Rng& rng) {
  const int w = c.width_px;
  const int h = c.height_px;
  const cv::Mat fine = ValueNoise(w, h, 1.5, 1.5, rng);
  const cv::Mat mid = Detail(c, c.Px(0.2, 8.0), rng, 0.7);
  const cv::Mat stains = ValueNoise(w, h, c.Px(2.0, 32.0), c.Px(2.0, 32.0), rng);
  const float grey = static_cast<float>(rng.Uniform(0.28, 0.38));
  cv::Mat shade(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    const float* f = fine.ptr<float>(y);
    const float* m = mid.ptr<float>(y);
    const float* s = stains.ptr<float>(y);
    float* o = shade.ptr<float>(y);
    for (int x = 0; x < w; ++x) o[x] = grey * (1.0f + 0.22f * f[x] + 0.15f * m[x] + 0.2f * s[x]);
  }
  cv::Mat img = ToBgr8(shade, shade * 1.0, shade * 1.05);
  const int stones = w * h / 30;
  for (int i = 0; i < stones; ++i) {
    const cv::Point p(static_cast<int>(rng.Uniform(0, w)), static_cast<int>(rng.Uniform(0, h)));
    const double v = 255 * grey * rng.Uniform(0.3, 2.2);
    cv::circle(img, p, static_cast<int>(rng.UniformInt(0, 1)), cv::Scalar(v, v, v), cv::FILLED);
  }
  const int cracks = static_cast<int>(w * h / 400000) + 2;
  for (int i = 0; i < cracks; ++i) {
    cv::Point2d p(rng.Uniform(0, w), rng.Uniform(0, h));
    double a = rng.Uniform(0.0, 2.0 * std::numbers::pi);
    const int steps = static_cast<int>(rng.UniformInt(20, 60));
    for (int k = 0; k < steps; ++k) {
      a += rng.Uniform(-0.6, 0.6);
      const cv::Point2d q = p + c.Px(0.02, 2.0) * cv::Point2d(std::cos(a), std::sin(a));
      cv::line(img, p, q, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
      p = q;
    }
  }
  return img;
}

cv::Mat BakePlainTexture(const TextureCanvas& c, Rng& rng) {
  const int w = c.width_px;
  const int h = c.height_px;
  const cv::Mat wash = ValueNoise(w, h, w / 2.0, h / 2.0, rng);
  const Rgb paint = Jitter({0.80f, 0.78f, 0.74f}, 0.08, 0.06, rng);
  Planes out(w, h);
  for (int y = 0; y < h; ++y) {
    const float* v = wash.ptr<float>(y);
    for (int x = 0; x < w; ++x) out.Set(x, y, paint, 1.0f + 0.015f * v[x]);
  }
  return out.Bgr();
}

}  // namespace mavis::sim::internal
