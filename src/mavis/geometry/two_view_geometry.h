#pragma once

// Two-view initialisation: the relative pose and the triangulated points of two calibrated
// views, with the model chosen between essential matrix (general scene) and homography (planar
// scene or small baseline) by the ORB-SLAM score ratio R_H = S_H / (S_H + S_E), and an explicit
// reason whenever the views cannot give a reliable start (too few matches, too little parallax,
// ambiguous homography decomposition, too many points behind the cameras). Used by slam's map
// initialisation and by recon's incremental SfM.
//
// Coordinates are normalised (z = 1 plane); thresholds are in pixels through focal_px. The
// model scores use ORB-SLAM's chi-square truncation at sigma = 1 px (5.991 for the homography's
// transfer errors, 3.841 inlier / 5.991 score for the epipolar distances). A decomposition's
// "good" points are inliers triangulated in front of both cameras with reprojection errors
// within 2 max_error_px; points behind count only with parallax >= min_point_parallax_deg
// (a ray pair of lower parallax can flip its depth sign with noise).
// The result's translation has unit length: scale is unobservable from two views.

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/essential.h"
#include "mavis/geometry/homography.h"
#include "mavis/geometry/se3.h"

namespace mavis {

enum class TwoViewModel { kNone, kEssential, kHomography };

enum class TwoViewFailure {
  kNone,
  kInvalidInput,  // a coordinate is NaN or infinite
  kTooFewCorrespondences,
  kTooFewInliers,
  kTooLittleParallax,  // median triangulation angle below min_parallax_deg
  kAmbiguous,          // two decompositions explain the data about equally well
  kPointsBehind,       // more than max_behind_ratio of the inliers behind a camera
};
// Lower-case words for messages and logs ("too little parallax").
std::string_view ToString(TwoViewFailure failure);

struct TwoViewOptions {
  double focal_px = 500.0;
  double max_error_px = 1.5;
  int min_inliers = 50;
  double min_parallax_deg = 1.0;        // median over the triangulated inliers
  double min_point_parallax_deg = 0.5;  // a point below this is not triangulated
  double max_behind_ratio = 0.2;        // thesis maxCameraBackRatio
  double homography_ratio = 0.45;       // R_H above this selects the homography
  double max_ambiguity = 0.75;          // second-best decomposition's good points / best's, at most
  RansacOptions ransac{};               // threshold comes from max_error_px
  void Check() const;
};

struct TwoViewResult {
  bool success = false;
  TwoViewFailure failure = TwoViewFailure::kNone;
  std::string message;  // human-readable, with the numbers (e.g. "median parallax 0.4 deg < 1")
  TwoViewModel model = TwoViewModel::kNone;
  double homography_ratio = 0.0;  // R_H
  SE3d T_2_1;                     // |t| = 1
  std::vector<char> inlier_mask;  // of the chosen model
  // One per correspondence; valid where triangulated_mask is set (in camera-1 coordinates).
  std::vector<Eigen::Vector3d> points_1;
  std::vector<char> triangulated_mask;
  int num_triangulated = 0;
  double median_parallax_deg = 0.0;
};

TwoViewResult EstimateTwoViewGeometry(std::span<const Eigen::Vector2d> x1,
                                      std::span<const Eigen::Vector2d> x2,
                                      const TwoViewOptions& options);

}  // namespace mavis
