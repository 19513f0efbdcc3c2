#pragma once

// Inter-camera feature matching for mapping (CoSLAM's NewMapPtsNCC, thesis notes 3.2 step 8),
// with ORB descriptors in place of NCC patches: for two cameras with known poses, a feature of
// camera a is compared with the features of camera b that lie within band_px of its epipolar
// line in b (and a's feature within band_px of the line of b's feature in a), by Hamming
// distance; the best must beat max_distance and the ratio test against the second best in the
// band, and the match must be mutual. Pixels are measured on the z = 1 plane and scaled by each
// camera's mean focal length, so distortion is handled by the caller's unprojection.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/geometry/se3.h"

namespace mavis::coslam {

struct EpipolarMatchOptions {
  double band_px = 8.0;
  int max_distance = 64;  // Hamming bits
  double max_ratio = 0.8;

  void Check() const;  // throws InvalidOptions naming the field
};

// The features of one camera taking part: normalised coordinates and descriptor rows.
struct EpipolarMatchSide {
  SE3d T_world_cam;
  double focal_px = 1.0;
  std::vector<Eigen::Vector2d> xn;
  cv::Mat descriptors;  // xn.size() rows, CV_8U
};

struct EpipolarMatch {
  int a = -1;  // index into side a
  int b = -1;
  int distance = 0;
  double epipolar_px = 0.0;  // in b's image
};

// Matches in ascending order of a. Sides with no baseline give no matches.
std::vector<EpipolarMatch> MatchAlongEpipolarLines(const EpipolarMatchSide& a,
                                                   const EpipolarMatchSide& b,
                                                   const EpipolarMatchOptions& options);

}  // namespace mavis::coslam
