#pragma once

// SensorEffects: what a real camera adds to the ideal rendered image, each an option, all
// deterministic given the seed and the frame timestamp: vignetting, Gaussian read noise and
// signal-dependent shot noise, and auto-exposure (a gain that adapts to the mean brightness
// with a time constant). Motion blur and rolling shutter are timing effects and live in
// CameraRenderer, which also applies the gain while rasterising (before 8-bit quantisation).
//
// Units: image values are digital numbers (DN, 0..255 for 8-bit images).

#include <array>
#include <cstdint>

#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/cameras/camera_model.h"

namespace mavis::sim {

enum class VignettingModel {
  kNone,
  kCos4,        // factor = 1 - strength + strength * cos^4(theta), theta = ray angle to the axis
  kPolynomial,  // factor = 1 + a1 r^2 + a2 r^4 + a3 r^6, r = radius / half image diagonal
};

struct SensorEffectsOptions {
  // Noise: sigma^2 = read_noise_sigma_dn^2 + shot_noise_gain_dn * value_dn, per pixel and
  // channel. shot_noise_gain_dn is the DN per photo-electron (0 = no shot noise).
  double read_noise_sigma_dn = 0.0;
  double shot_noise_gain_dn = 0.0;

  VignettingModel vignetting = VignettingModel::kNone;
  double vignetting_strength = 1.0;                         // kCos4, in [0, 1]
  std::array<double, 3> vignetting_polynomial = {0, 0, 0};  // kPolynomial a1 a2 a3

  // Auto-exposure: after every frame the gain moves towards target_mean_dn / mean * gain, in
  // the log domain, by 1 - exp(-dt / time_constant_s).
  bool auto_exposure = false;
  double initial_gain = 1.0;
  double target_mean_dn = 110.0;
  double exposure_time_constant_s = 0.15;
  double min_gain = 0.05;
  double max_gain = 16.0;

  std::uint64_t seed = 1;

  void Check() const;
  bool has_noise() const { return read_noise_sigma_dn > 0.0 || shot_noise_gain_dn > 0.0; }
};

class SensorEffects {
 public:
  SensorEffects(const SensorEffectsOptions& options, const CameraModel& camera);

  // The gain to render the frame at t_ns with.
  double gain() const { return gain_; }
  // Vignetting and noise, in place, on an 8-bit grey or colour image of the camera's size.
  // `noise_stream` (the frame timestamp) selects the noise: the same seed and stream give the
  // same noise, whatever was rendered before.
  void Apply(Timestamp noise_stream, cv::Mat* image) const;
  // Feeds the mean brightness of the frame taken at t_ns to the auto-exposure.
  void UpdateExposure(Timestamp t_ns, const cv::Mat& image);
  void ResetExposure();

  const SensorEffectsOptions& options() const { return options_; }

 private:
  SensorEffectsOptions options_;
  cv::Mat vignetting_q15_;  // CV_16UC1 factor * 2^15; empty without vignetting
  std::array<float, 256> noise_sigma_{};
  double gain_ = 1.0;
  bool has_previous_ = false;
  Timestamp previous_t_ns_ = 0;
};

}  // namespace mavis::sim
