#pragma once

// SIFT keypoints and descriptors (Lowe 2004) through cv::SIFT (OpenCV >= 4.4, features2d), for
// SfM (ch.6): scale- and rotation-invariant matches between images taken far apart.
//
// Keypoints are detected without a count limit, ordered by response (ties by position, scale
// and angle: cv::SIFT's own order depends on its threads), cut to max_features, then described,
// so the output is deterministic. Descriptors are L2-normalised rows; with root_sift they are
// RootSIFT (Arandjelović & Zisserman 2012: L1-normalised, then square-rooted, again of unit L2
// norm), whose Euclidean distance is the Hellinger distance of the original histograms and
// matches better. Pixels: OpenCV convention (docs/conventions.md).

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace mavis::features {

inline constexpr int kSiftDescriptorSize = 128;

struct SiftOptions {
  int max_features = 2000;           // strongest responses kept; 0: all
  double contrast_threshold = 0.04;  // cv::SIFT contrastThreshold (of the DoG, /num layers)
  double edge_threshold = 10.0;      // cv::SIFT edgeThreshold (principal curvature ratio)
  int num_octave_layers = 3;
  double sigma = 1.6;  // blur of octave 0's first layer
  bool root_sift = false;

  void Check() const;
};

struct SiftKeypoint {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  double size_px = 0.0;    // cv::KeyPoint::size: diameter of the described region
  double angle_rad = 0.0;  // cv::KeyPoint::angle in radians (OpenCV's SIFT orientation)
  double response = 0.0;
  int octave = 0;  // cv::KeyPoint::octave (packed octave, layer, sub-layer)
};

struct SiftFeatures {
  std::vector<SiftKeypoint> keypoints;
  cv::Mat descriptors;  // keypoints.size() x 128, CV_32F, unit L2 rows
};

// `image`: CV_8UC1, not empty (else MAVIS_CHECK). `mask`: empty or CV_8UC1 of the image size,
// 0 = no keypoint.
SiftFeatures DetectSift(const cv::Mat& image, const SiftOptions& options = {},
                        const cv::Mat& mask = cv::Mat());

}  // namespace mavis::features
