#pragma once

// The metric translation of a calibrated camera over a known plane, with the rotation known
// (from the gyro): the "self-motion" step of thesis chapter 3.
//
// Camera 1 sees the plane n^T X1 = d (n: unit normal in camera-1 coordinates pointing from the
// camera to the plane, d > 0: distance in metres). Camera 2 is at X2 = R X1 + t (R = R_c2_c1,
// t = t_c2_c1). Every point of the plane then satisfies X2 = (R + t n^T / d) X1, so for the
// normalised ray x1 (z = 1) with inverse depth s = n^T x1 / d:
//   x2 = pi(R x1 + s t),
// which is linear in t after multiplying out the projection. Three solvers share this model:
//  - SolvePlanarTranslation (thesis method 1, used by default): linear least squares on the
//    cross-multiplied equations of all correspondences, then Gauss–Newton on the reprojection
//    error. Three unknowns from 2N equations: well conditioned even when the motion is a
//    fraction of a pixel, where the 8 free entries of a general homography are mostly noise.
//  - TranslationFromHomography (the textbook form t/d = (H - R) n): least squares on the
//    entries, min over (lambda, t) of |lambda H - R - t n^T / d|_F, for comparison.
//  - SolveDifferentialFlow (method 2, PX4Flow-like): the de-rotated flow x2 - pi(R x1) is
//    linearised in t, flow = s / z [1 0 -x; 0 1 -y] t, and solved by linear least squares.
//    Exact for motion parallel to the image plane, first order otherwise.
// All residuals are in normalised image units (pixels / focal length).

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mavis::vo {

struct PlaneMotionPrior {
  Eigen::Matrix3d R_c2_c1 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d n_c1 = Eigen::Vector3d::UnitZ();  // unit, towards the plane
  double d_m = 1.0;                                 // camera 1 to the plane, > 0
};

struct TranslationEstimate {
  bool success = false;
  std::string message;                                // why not, when !success
  Eigen::Vector3d t_c2_c1 = Eigen::Vector3d::Zero();  // metres
  Eigen::Matrix3d cov_t = Eigen::Matrix3d::Zero();    // m^2
  // Reprojection error |x2 - pi(R x1 + s t)| per input point (infinity for a ray that misses
  // the plane), and their RMS over the used points; normalised units.
  std::vector<double> residuals;
  double rms_residual = 0.0;
  int num_points = 0;  // points that entered the solve
  // sigma_min / sigma_max of the in-plane part of t, from its covariance (the part
  // along n marginalised out): 1 when horizontal motion is equally well determined in every
  // direction, near 0 when one direction is not (all points in one small cluster, where
  // sideways motion and motion along the axis look alike).
  double plane_conditioning = 0.0;
};

struct TranslationSolveOptions {
  int gauss_newton_iterations = 3;
  // Floor of the residual sigma used for cov_t (normalised units), so that a perfect fit does
  // not claim zero uncertainty.
  double min_sigma = 1e-4;

  void Check() const;
};

// `use`, when not empty, selects the points (1 = use); residuals are reported for all points.
TranslationEstimate SolvePlanarTranslation(std::span<const Eigen::Vector2d> x1,
                                           std::span<const Eigen::Vector2d> x2,
                                           const PlaneMotionPrior& prior,
                                           std::span<const char> use = {},
                                           const TranslationSolveOptions& options = {});

TranslationEstimate TranslationFromHomography(const Eigen::Matrix3d& H,
                                              std::span<const Eigen::Vector2d> x1,
                                              std::span<const Eigen::Vector2d> x2,
                                              const PlaneMotionPrior& prior,
                                              std::span<const char> use = {},
                                              const TranslationSolveOptions& options = {});

TranslationEstimate SolveDifferentialFlow(std::span<const Eigen::Vector2d> x1,
                                          std::span<const Eigen::Vector2d> x2,
                                          const PlaneMotionPrior& prior,
                                          std::span<const char> use = {},
                                          const TranslationSolveOptions& options = {});

}  // namespace mavis::vo
