#pragma once

// KltTracker: pyramidal Lucas–Kanade point tracking between two 8-bit grey images
// (cv::calcOpticalFlowPyrLK), with a forward–backward consistency check and a border check,
// and a status for every point.
//
// A KltPyramid is built once per image (cv::buildOpticalFlowPyramid with precomputed Scharr
// gradients and the padding calcOpticalFlowPyrLK needs) and used for both directions, so a
// frame's gradients are computed once although it serves as the "previous" image twice (forward
// from it into the next frame, backward into it from the next frame). features::ImagePyramid
// holds unpadded levels without gradients, which calcOpticalFlowPyrLK cannot take directly;
// its levels are the same pyrDown images (BORDER_REFLECT_101).
//
// Forward–backward check (Kalal et al. 2010): every point tracked prev -> next is tracked back
// next -> prev; the distance between the start point and the back-tracked point is
// fb_error_px. Back-tracking starts at the forward result, or, when a prediction was given,
// at the start point moved by (forward result - prediction), so that a prediction which
// bridged a motion beyond the pyramid's reach is bridged back. Pixels: OpenCV convention
// (docs/conventions.md).
//
// Gain compensation (option gain_compensation, off by default): OpenCV's LK assumes constant
// brightness, so an exposure change (auto-exposure of a MAV camera) biases or breaks it. With
// the option on, Track estimates a global affine brightness model next ≈ gain * prev + bias,
// first from the two images' grey-level quantiles (a monotone change maps quantiles onto
// quantiles; saturated ones are left out), then robustly (Huber IRLS) from the pixel pairs of
// the tracked windows, and tracks against the new pyramid mapped into the previous image's
// brightness ((next - bias) / gain, which cannot clip pixels that are not already saturated).
// The estimate is returned through KltGain.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace mavis::features {

struct KltTrackerOptions {
  int window_size_px = 15;  // square LK window at every level, odd
  int num_levels = 3;       // pyramid levels including full resolution (maxLevel + 1)
  int max_iterations = 20;
  double epsilon_px = 0.01;      // LK stops when an update is below this
  double min_eigenvalue = 1e-4;  // calcOpticalFlowPyrLK minEigThreshold (per window pixel)
  bool forward_backward_check = true;
  double max_forward_backward_error_px = 0.5;
  double border_px = 1.0;  // a tracked point must lie this far inside the image
  // Estimate and undo a global gain/bias between the two images (see above).
  bool gain_compensation = false;
  // Estimates with gain outside [1 / max_gain, max_gain] are not trusted (gain 1, bias 0 used).
  double max_gain = 4.0;

  void Check() const;
};

enum class KltStatus : std::uint8_t {
  kTracked,
  kNotFound,         // LK failed (no convergence, flat window, left the image at some level)
  kOutOfImage,       // converged closer than border_px to the image border
  kForwardBackward,  // back-tracking ended farther than max_forward_backward_error_px
};
std::string_view ToString(KltStatus status);

struct KltPoint {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // position in the next image
  KltStatus status = KltStatus::kNotFound;
  double fb_error_px = 0.0;  // forward–backward distance (0 when the check is off)
};

// Global brightness change between two images: next ≈ gain * prev + bias (grey levels).
struct KltGain {
  double gain = 1.0;
  double bias = 0.0;
  int num_samples = 0;   // pixel pairs (or quantiles) behind the estimate; 0: not estimated
  bool refined = false;  // from the tracked windows (else from the quantiles only)
};

// The padded pyramid (with gradients) of one image, as calcOpticalFlowPyrLK consumes it.
class KltPyramid {
 public:
  KltPyramid() = default;

  bool empty() const { return levels_.empty(); }
  const cv::Size& size() const { return size_; }
  int num_levels() const { return num_levels_; }
  int window_size_px() const { return window_size_px_; }
  const std::vector<cv::Mat>& levels() const { return levels_; }

 private:
  friend class KltTracker;
  // Level 0 without padding (a view into levels_[0]).
  cv::Mat image() const { return levels_.empty() ? cv::Mat() : levels_[0]; }
  std::vector<cv::Mat> levels_;  // image, gradients, image, gradients, ... (OpenCV layout)
  cv::Size size_;
  int num_levels_ = 0;
  int window_size_px_ = 0;
};

class KltTracker {
 public:
  explicit KltTracker(const KltTrackerOptions& options = {});

  // `image`: CV_8UC1, not empty (else MAVIS_CHECK). The pyramid owns copies of the pixels.
  KltPyramid BuildPyramid(const cv::Mat& image) const;
  // The same into *pyramid, reusing its buffers when the size matches (no allocation per
  // frame in a tracking loop).
  void BuildPyramid(const cv::Mat& image, KltPyramid* pyramid) const;

  // Tracks `prev_uv` from `prev` into `next` (same size, built by this tracker's options).
  // `predicted_uv`, when not empty (same length as prev_uv), is the initial guess in `next`,
  // e.g. the gyro-predicted position; otherwise LK starts at prev_uv. Returns one KltPoint per
  // input point, in order. With gain_compensation, *gain (when not null) receives the
  // estimated brightness change; without it, *gain is set to the identity.
  std::vector<KltPoint> Track(const KltPyramid& prev, const KltPyramid& next,
                              std::span<const Eigen::Vector2d> prev_uv,
                              std::span<const Eigen::Vector2d> predicted_uv = {},
                              KltGain* gain = nullptr) const;

  // The brightness change from the grey-level quantiles of two images (CV_8UC1, any sizes):
  // cheap, needs no correspondences, exact for a pure exposure change of a static view.
  KltGain EstimateGainFromQuantiles(const cv::Mat& prev, const cv::Mat& next) const;

  const KltTrackerOptions& options() const { return options_; }

 private:
  std::vector<KltPoint> TrackLevels(const KltPyramid& prev, const std::vector<cv::Mat>& next,
                                    const cv::Size& next_size,
                                    std::span<const Eigen::Vector2d> prev_uv,
                                    std::span<const Eigen::Vector2d> predicted_uv) const;
  KltTrackerOptions options_;
};

}  // namespace mavis::features
