#pragma once

// ORB (Rublee et al. 2011): oriented FAST corners with rotated BRIEF descriptors, for matching a
// query frame against a map (SLAM relocalisation, ch.4) and for putative matches between
// images (SfM, ch.6).
//
// ComputeOrbDescriptors describes given points (e.g. KLT tracks of a keyframe): the orientation
// is the intensity centroid of a radius-15 disc (atan2(m01, m10), image axes, so a rotated copy
// of the image gives rotated angles and the same descriptors), and each of the 256 bits compares
// two pixels of the 7x7-Gaussian-blurred (sigma 2) image at a pair of a fixed pattern, rotated by
// that angle, inside a 31x31 patch. The pattern is isotropic Gaussian (BRIEF "G II", sigma 31/5)
// drawn once from a fixed seed: the same on every platform, but not OpenCV's learned one, so
// these descriptors are not interchangeable with cv::ORB's. A point whose rotated patch would
// leave the image (closer than kOrbBorderPx to the border, at the descriptor's scale) is invalid.
//
// DetectAndDescribeOrb detects grid-distributed FAST corners (GridDetector, kFast) on a
// scale pyramid (factor scale_factor between levels, as ORB-SLAM) and describes them.
//
// Pixels: OpenCV convention (docs/conventions.md); a level of scale s maps pixel u to
// (u + 0.5) / s - 0.5 (cv::resize). Deterministic.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace mavis::features {

inline constexpr int kOrbDescriptorBytes = 32;
// Half extent of the rotated 31x31 patch (15 sqrt 2, rounded up): pixels of margin needed.
inline constexpr int kOrbBorderPx = 22;

struct OrbOptions {
  // The descriptor is computed on the image reduced by this factor (a pyramid level of scale
  // `scale`): the patch then spans 31 * scale input pixels. 1: full resolution.
  double scale = 1.0;

  void Check() const;
};

struct OrbDescriptors {
  cv::Mat descriptors;              // N x 32, CV_8U; the rows of invalid points are zero
  std::vector<std::uint8_t> valid;  // 1: described; 0: too close to the border
  std::vector<double> angle_rad;    // orientation (u axis towards v axis); 0 when invalid

  int num_valid() const;
};

// Describes `uv_px` (input pixels) in `image` (CV_8UC1, not empty; else MAVIS_CHECK).
OrbDescriptors ComputeOrbDescriptors(const cv::Mat& image, std::span<const Eigen::Vector2d> uv_px,
                                     const OrbOptions& options = {});

struct OrbFeatureOptions {
  int max_features = 1000;    // over all levels, shared in proportion to each level's area
  int num_levels = 8;         // pyramid levels including full resolution
  double scale_factor = 1.2;  // between consecutive levels
  int fast_threshold = 12;    // cv::FAST threshold, grey levels
  // Corner floor as the weakest-direction RMS gradient (GridDetector::min_corner_gradient).
  double min_corner_gradient = 2.0;

  void Check() const;
};

struct OrbKeypoint {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // in the input image
  int level = 0;
  double scale = 1.0;  // scale_factor^level: input pixels per level pixel
  double angle_rad = 0.0;
  double score = 0.0;  // GridDetector score at its level
};

struct OrbFeatures {
  std::vector<OrbKeypoint> keypoints;  // level by level, row-major cells within a level
  cv::Mat descriptors;                 // keypoints.size() x 32, CV_8U
};

// FAST + ORB over the whole image (CV_8UC1, not empty; else MAVIS_CHECK), grid-distributed at
// every level. `mask`: empty or CV_8UC1 of the image size, 0 = no feature.
OrbFeatures DetectAndDescribeOrb(const cv::Mat& image, const OrbFeatureOptions& options = {},
                                 const cv::Mat& mask = cv::Mat());

}  // namespace mavis::features
