#include "mavis/features/orb.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/features/grid_detector.h"

namespace mavis::features {
namespace {

constexpr int kHalfPatch = 15;
constexpr int kNumBits = 8 * kOrbDescriptorBytes;
constexpr std::uint64_t kPatternSeed = 0x0b5eed;

struct Pair {
  float x1, y1, x2, y2;
};

// 256 point pairs, isotropic Gaussian around the centre (BRIEF G II), clipped to the patch.
const std::array<Pair, kNumBits>& Pattern() {
  static const std::array<Pair, kNumBits> pattern = [] {
    Rng rng(kPatternSeed);
    const double sigma = (2 * kHalfPatch + 1) / 5.0;
    auto coordinate = [&] {
      for (;;) {
        const double c = std::round(rng.Gaussian(0.0, sigma));
        if (std::abs(c) <= kHalfPatch) return static_cast<float>(c);
      }
    };
    std::array<Pair, kNumBits> p{};
    for (Pair& pair : p) {
      do {
        pair = {coordinate(), coordinate(), coordinate(), coordinate()};
      } while (pair.x1 == pair.x2 && pair.y1 == pair.y2);
    }
    return p;
  }();
  return pattern;
}

// Half width of the radius-15 disc on each row (row offset 0..15).
const std::array<int, kHalfPatch + 1>& DiscHalfWidths() {
  static const std::array<int, kHalfPatch + 1> widths = [] {
    std::array<int, kHalfPatch + 1> w{};
    for (int dv = 0; dv <= kHalfPatch; ++dv) {
      w[dv] = static_cast<int>(std::floor(std::sqrt(kHalfPatch * kHalfPatch - dv * dv + 0.5)));
    }
    return w;
  }();
  return widths;
}

double IntensityCentroidAngle(const cv::Mat& image, int iu, int iv) {
  const auto& widths = DiscHalfWidths();
  double m10 = 0.0, m01 = 0.0;
  for (int dv = -kHalfPatch; dv <= kHalfPatch; ++dv) {
    const unsigned char* row = image.ptr<unsigned char>(iv + dv) + iu;
    const int w = widths[std::abs(dv)];
    int row_sum = 0, row_moment = 0;
    for (int du = -w; du <= w; ++du) {
      row_sum += row[du];
      row_moment += du * row[du];
    }
    m10 += row_moment;
    m01 += static_cast<double>(dv) * row_sum;
  }
  return std::atan2(m01, m10);
}

// Describes level-pixel points of one level into rows of `out` (level, its blurred copy).
void DescribeLevel(const cv::Mat& level, const cv::Mat& blurred,
                   std::span<const Eigen::Vector2d> uv_level, std::span<const int> rows,
                   OrbDescriptors* out) {
  const auto& pattern = Pattern();
  for (size_t k = 0; k < uv_level.size(); ++k) {
    const int i = rows[k];
    const Eigen::Vector2d& uv = uv_level[k];
    if (!uv.allFinite()) continue;
    const int iu = static_cast<int>(std::lround(uv.x()));
    const int iv = static_cast<int>(std::lround(uv.y()));
    if (iu < kOrbBorderPx || iv < kOrbBorderPx || iu >= level.cols - kOrbBorderPx ||
        iv >= level.rows - kOrbBorderPx) {
      continue;
    }
    const double angle = IntensityCentroidAngle(level, iu, iv);
    const float c = static_cast<float>(std::cos(angle));
    const float s = static_cast<float>(std::sin(angle));
    const float u0 = static_cast<float>(uv.x());
    const float v0 = static_cast<float>(uv.y());
    auto value = [&](float x, float y) {
      const int u = static_cast<int>(std::lround(u0 + c * x - s * y));
      const int v = static_cast<int>(std::lround(v0 + s * x + c * y));
      return blurred.at<unsigned char>(v, u);
    };
    unsigned char* desc = out->descriptors.ptr<unsigned char>(i);
    for (int byte = 0; byte < kOrbDescriptorBytes; ++byte) {
      unsigned int bits = 0;
      for (int b = 0; b < 8; ++b) {
        const Pair& p = pattern[8 * byte + b];
        bits |= static_cast<unsigned int>(value(p.x1, p.y1) < value(p.x2, p.y2)) << b;
      }
      desc[byte] = static_cast<unsigned char>(bits);
    }
    out->valid[i] = 1;
    out->angle_rad[i] = angle;
  }
}

cv::Mat Blurred(const cv::Mat& image) {
  cv::Mat blurred;
  cv::GaussianBlur(image, blurred, cv::Size(7, 7), 2.0, 2.0, cv::BORDER_REFLECT_101);
  return blurred;
}

cv::Mat Reduced(const cv::Mat& image, double scale) {
  if (scale == 1.0) return image;
  const cv::Size size(std::max(1, static_cast<int>(std::lround(image.cols / scale))),
                      std::max(1, static_cast<int>(std::lround(image.rows / scale))));
  cv::Mat out;
  cv::resize(image, out, size, 0, 0, cv::INTER_AREA);
  return out;
}

void CheckImage(const cv::Mat& image, const char* who) {
  MAVIS_CHECK(!image.empty(), "{} needs a non-empty image", who);
  MAVIS_CHECK(image.type() == CV_8UC1, "{} needs an 8-bit grey image, got {}", who,
              cv::typeToString(image.type()));
}

}  // namespace

void OrbOptions::Check() const { MAVIS_CHECK_OPTION_GE(scale, 1.0); }

void OrbFeatureOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(max_features, 0);
  MAVIS_CHECK_OPTION_GE(num_levels, 1);
  MAVIS_CHECK_OPTION_LE(num_levels, 16);
  MAVIS_CHECK_OPTION_GT(scale_factor, 1.0);
  MAVIS_CHECK_OPTION_GE(fast_threshold, 1);
  MAVIS_CHECK_OPTION_LE(fast_threshold, 254);
  MAVIS_CHECK_OPTION_GE(min_corner_gradient, 0.0);
}

int OrbDescriptors::num_valid() const {
  return static_cast<int>(std::count(valid.begin(), valid.end(), 1));
}

OrbDescriptors ComputeOrbDescriptors(const cv::Mat& image, std::span<const Eigen::Vector2d> uv_px,
                                     const OrbOptions& options) {
  CheckImage(image, "ComputeOrbDescriptors");
  options.Check();
  const int n = static_cast<int>(uv_px.size());
  OrbDescriptors out;
  out.descriptors = cv::Mat::zeros(n, kOrbDescriptorBytes, CV_8U);
  out.valid.assign(n, 0);
  out.angle_rad.assign(n, 0.0);
  if (n == 0) return out;
  const cv::Mat level = Reduced(image, options.scale);
  std::vector<Eigen::Vector2d> uv_level(uv_px.begin(), uv_px.end());
  std::vector<int> rows(n);
  for (int i = 0; i < n; ++i) {
    rows[i] = i;
    if (options.scale != 1.0) {
      uv_level[i] = (uv_level[i].array() + 0.5) / options.scale - 0.5;
    }
  }
  DescribeLevel(level, Blurred(level), uv_level, rows, &out);
  return out;
}

OrbFeatures DetectAndDescribeOrb(const cv::Mat& image, const OrbFeatureOptions& options,
                                 const cv::Mat& mask) {
  CheckImage(image, "DetectAndDescribeOrb");
  options.Check();
  MAVIS_CHECK(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == image.size()),
              "DetectAndDescribeOrb mask must be CV_8UC1 of the image size");
  // Features per level in proportion to the level's area: n_l ~ s^(-2 l).
  const double f = 1.0 / (options.scale_factor * options.scale_factor);
  const double first = options.max_features * (1.0 - f) / (1.0 - std::pow(f, options.num_levels));
  OrbFeatures result;
  std::vector<OrbDescriptors> per_level;
  double scale = 1.0;
  int remaining = options.max_features;
  for (int l = 0; l < options.num_levels && remaining > 0; ++l, scale *= options.scale_factor) {
    const cv::Mat level = Reduced(image, scale);
    if (level.cols <= 2 * kOrbBorderPx + 2 || level.rows <= 2 * kOrbBorderPx + 2) break;
    const int budget =
        l + 1 == options.num_levels
            ? remaining
            : std::min(remaining, static_cast<int>(std::lround(first * std::pow(f, l))));
    if (budget <= 0) continue;
    GridDetectorOptions grid;
    grid.max_features = budget;
    grid.method = CornerMethod::kFast;
    grid.fast_threshold = options.fast_threshold;
    grid.min_corner_gradient = options.min_corner_gradient;
    grid.quality_level = 0.001;
    grid.min_distance_px = 3.0;
    grid.border_px = kOrbBorderPx;
    cv::Mat level_mask;
    if (!mask.empty()) {
      cv::resize(mask, level_mask, level.size(), 0, 0, cv::INTER_NEAREST);
    }
    const std::vector<Corner> corners = GridDetector(grid).Detect(level, {}, level_mask);
    std::vector<Eigen::Vector2d> uv(corners.size());
    std::vector<int> rows(corners.size());
    for (size_t i = 0; i < corners.size(); ++i) {
      uv[i] = corners[i].uv_px;
      rows[i] = static_cast<int>(i);
    }
    OrbDescriptors d;
    d.descriptors = cv::Mat::zeros(static_cast<int>(uv.size()), kOrbDescriptorBytes, CV_8U);
    d.valid.assign(uv.size(), 0);
    d.angle_rad.assign(uv.size(), 0.0);
    DescribeLevel(level, Blurred(level), uv, rows, &d);
    for (size_t i = 0; i < corners.size(); ++i) {
      if (!d.valid[i]) continue;
      OrbKeypoint kp;
      kp.uv_px = (uv[i].array() + 0.5) * scale - 0.5;
      kp.level = l;
      kp.scale = scale;
      kp.angle_rad = d.angle_rad[i];
      kp.score = corners[i].score;
      result.keypoints.push_back(kp);
      result.descriptors.push_back(d.descriptors.row(static_cast<int>(i)));
      --remaining;
    }
  }
  if (result.descriptors.empty()) result.descriptors.create(0, kOrbDescriptorBytes, CV_8U);
  return result;
}

}  // namespace mavis::features
