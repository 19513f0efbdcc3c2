#include "mavis/sim/sensor_effects.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"

namespace mavis::sim {
namespace {

// A cheap unit Gaussian from one 64-bit draw: the sum of four 16-bit uniforms (Irwin-Hall),
// rescaled. Its tails stop at 3.5 sigma, which no sensor-noise use here can tell apart, and it
// is several times faster than Box-Muller over a whole image.
inline float FastGaussian(Rng& rng) {
  const std::uint64_t r = rng.NextU64();
  const float sum =
      static_cast<float>((r & 0xffff) + ((r >> 16) & 0xffff) + ((r >> 32) & 0xffff) + (r >> 48));
  constexpr float kMean = 4.0f * 65535.0f / 2.0f;
  constexpr float kScale = 1.7320508f / 65535.0f;  // sqrt(12 / 4) per unit range
  return (sum - kMean) * kScale;
}

}  // namespace

void SensorEffectsOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(read_noise_sigma_dn, 0.0);
  MAVIS_CHECK_OPTION_GE(shot_noise_gain_dn, 0.0);
  MAVIS_CHECK_OPTION_GE(vignetting_strength, 0.0);
  MAVIS_CHECK_OPTION_LE(vignetting_strength, 1.0);
  MAVIS_CHECK_OPTION_GT(initial_gain, 0.0);
  MAVIS_CHECK_OPTION_GT(target_mean_dn, 0.0);
  MAVIS_CHECK_OPTION_LT(target_mean_dn, 255.0);
  MAVIS_CHECK_OPTION_GT(exposure_time_constant_s, 0.0);
  MAVIS_CHECK_OPTION_GT(min_gain, 0.0);
  MAVIS_CHECK_OPTION_GE(max_gain, min_gain);
}

SensorEffects::SensorEffects(const SensorEffectsOptions& options, const CameraModel& camera)
    : options_(options) {
  options_.Check();
  gain_ = std::clamp(options_.initial_gain, options_.min_gain, options_.max_gain);
  for (int v = 0; v < 256; ++v) {
    noise_sigma_[v] =
        static_cast<float>(std::sqrt(options_.read_noise_sigma_dn * options_.read_noise_sigma_dn +
                                     options_.shot_noise_gain_dn * v));
  }
  if (options_.vignetting == VignettingModel::kNone) return;
  const int w = camera.width();
  const int h = camera.height();
  const CameraParameters p = camera.parameters();
  const double cu = p.intrinsics.size() >= 4 ? p.intrinsics[2] : (w - 1) / 2.0;
  const double cv = p.intrinsics.size() >= 4 ? p.intrinsics[3] : (h - 1) / 2.0;
  const double half_diagonal = 0.5 * std::hypot(w, h);
  vignetting_q15_.create(h, w, CV_16UC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      double factor = 1.0;
      if (options_.vignetting == VignettingModel::kCos4) {
        Eigen::Vector3d ray;
        if (camera.Unproject(Eigen::Vector2d(u, v), &ray)) {
          const double c = 1.0 / ray.norm();  // ray is (x, y, 1)
          factor =
              1.0 - options_.vignetting_strength + options_.vignetting_strength * c * c * c * c;
        }
      } else {
        const double r2 =
            (std::pow(u - cu, 2) + std::pow(v - cv, 2)) / (half_diagonal * half_diagonal);
        const auto& a = options_.vignetting_polynomial;
        factor = 1.0 + r2 * (a[0] + r2 * (a[1] + r2 * a[2]));
      }
      vignetting_q15_.at<std::uint16_t>(v, u) =
          static_cast<std::uint16_t>(std::lround(std::clamp(factor, 0.0, 1.99) * 32768.0));
    }
  }
}

void SensorEffects::Apply(Timestamp noise_stream, cv::Mat* image) const {
  MAVIS_CHECK(image->depth() == CV_8U);
  const int channels = image->channels();
  if (!vignetting_q15_.empty()) {
    MAVIS_CHECK(image->rows == vignetting_q15_.rows && image->cols == vignetting_q15_.cols);
    for (int v = 0; v < image->rows; ++v) {
      std::uint8_t* row = image->ptr<std::uint8_t>(v);
      const std::uint16_t* f = vignetting_q15_.ptr<std::uint16_t>(v);
      for (int u = 0; u < image->cols; ++u) {
        for (int c = 0; c < channels; ++c) {
          const std::uint32_t x =
              (row[u * channels + c] * static_cast<std::uint32_t>(f[u]) + 16384) >> 15;
          row[u * channels + c] = static_cast<std::uint8_t>(std::min<std::uint32_t>(x, 255));
        }
      }
    }
  }
  if (!options_.has_noise()) return;
  Rng rng = Rng(options_.seed).Fork(static_cast<std::uint64_t>(noise_stream));
  for (int v = 0; v < image->rows; ++v) {
    std::uint8_t* row = image->ptr<std::uint8_t>(v);
    const int n = image->cols * channels;
    for (int k = 0; k < n; ++k) {
      const float value = row[k] + noise_sigma_[row[k]] * FastGaussian(rng);
      row[k] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
    }
  }
}

void SensorEffects::UpdateExposure(Timestamp t_ns, const cv::Mat& image) {
  if (!options_.auto_exposure) return;
  const bool first = !has_previous_;
  const double dt = first ? 0.0 : ToSeconds(t_ns - previous_t_ns_);
  has_previous_ = true;
  previous_t_ns_ = t_ns;
  if (first || dt <= 0.0) return;
  const cv::Scalar mean_channels = cv::mean(image);
  double mean = 0.0;
  for (int c = 0; c < image.channels(); ++c) mean += mean_channels[c] / image.channels();
  const double target_gain = gain_ * options_.target_mean_dn / std::max(mean, 0.5);
  const double alpha = 1.0 - std::exp(-dt / options_.exposure_time_constant_s);
  const double log_gain = std::log(gain_) + alpha * (std::log(target_gain) - std::log(gain_));
  gain_ = std::clamp(std::exp(log_gain), options_.min_gain, options_.max_gain);
}

void SensorEffects::ResetExposure() {
  gain_ = std::clamp(options_.initial_gain, options_.min_gain, options_.max_gain);
  has_previous_ = false;
}

}  // namespace mavis::sim
