#pragma once

// Features of a set of images for structure from motion: SIFT keypoints (OpenCV's detector) with
// RootSIFT descriptors (L1-normalised, square-rooted, so that the L2 distance of the result is the
// Hellinger distance of the originals, Arandjelovic and Zisserman 2012) and the colour under each
// keypoint for the sparse point cloud.
//
// Keypoints are pixels in the OpenCV convention (docs/conventions.md), of the image as given.

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mavis/geometry/point_cloud.h"

namespace mavis::recon {

struct SiftOptions {
  int max_features = 4000;           // strongest by detector response; 0: all
  double contrast_threshold = 0.02;  // OpenCV's is 0.04; lower keeps weak texture (Middlebury)
  // An image with fewer keypoints is detected again at a quarter of the contrast threshold
  // (dark, weakly textured objects such as Middlebury's dino give ~200 at 0.02); 0: never.
  int min_features = 1000;
  double min_features_contrast_scale = 0.25;  // of contrast_threshold for that second pass
  // Foreground mask for objects before a dark background (Middlebury): detect only where a
  // pixel brighter than this grey level lies within foreground_dilate_px, so that the lower
  // contrast threshold finds the object's faint texture rather than the background's noise.
  // 0: no mask.
  int foreground_min_grey = 0;
  int foreground_dilate_px = 6;
  double edge_threshold = 10.0;
  int num_octave_layers = 3;
  bool root_sift = true;
  int num_threads = 2;  // images in parallel; 0: OpenCV's default

  void Check() const;  // throws InvalidOptions naming the field
};

struct ImageFeatures {
  std::vector<Eigen::Vector2d> uv_px;
  std::vector<Rgb8> colors;  // one per keypoint
  cv::Mat descriptors;       // CV_32F, one row of 128 per keypoint, unit L2 norm
  int size() const { return static_cast<int>(uv_px.size()); }
};

// One image (CV_8UC1 grey or CV_8UC3 BGR). An empty image is a bug (MAVIS_CHECK).
ImageFeatures DetectSiftFeatures(const cv::Mat& image, const SiftOptions& options);

// All images; progress(done, total) is called from the calling thread after each image.
std::vector<ImageFeatures> ExtractFeatures(
    const std::vector<cv::Mat>& images, const SiftOptions& options,
    const std::function<void(int done, int total)>& progress = {});

}  // namespace mavis::recon
