#pragma once

// HomographyEstimator: a plane-induced homography x2 ~ H x1 from point correspondences, robust
// to outliers. Hartley-normalised 4-point DLT inside RANSAC (MSAC scoring, seeded Rng, adaptive
// iteration count), then the normalised DLT on all inliers, then Levenberg–Marquardt on the
// symmetric transfer error of the inliers, then the inlier set of the refined H.
//
// The points are inhomogeneous 2D coordinates in any one unit; FlowOdometry passes undistorted
// normalised camera coordinates (the z = 1 plane, CameraModel::Unproject), so H is the
// calibrated homography R + t n^T / d up to scale, and the threshold is pixels / focal length.
// H is returned scaled to unit Frobenius norm with a positive H(2,2). Deterministic: the same
// points and seed give the same H and inliers.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mavis::vo {

struct HomographyEstimatorOptions {
  // A point is an inlier when its symmetric transfer error
  // sqrt((|pi(H x1) - x2|^2 + |pi(H^-1 x2) - x1|^2) / 2) is at most this (point units).
  double inlier_threshold = 0.01;
  double confidence = 0.999;  // of drawing one all-inlier sample, for the adaptive stop
  int min_iterations = 5;
  int max_iterations = 300;
  int max_refine_iterations = 10;  // LM; 0 keeps the DLT of the inliers
  std::uint64_t seed = 1;

  void Check() const;
};

struct HomographyResult {
  bool success = false;
  std::string message;                              // why not, when !success
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();  // x2 ~ H x1
  std::vector<char> inlier_mask;                    // one per correspondence
  int num_inliers = 0;
  int num_iterations = 0;  // RANSAC samples drawn
  double rms_error = 0.0;  // symmetric transfer error over the inliers, point units
};

class HomographyEstimator {
 public:
  explicit HomographyEstimator(const HomographyEstimatorOptions& options = {});

  // x1[i] <-> x2[i]; needs at least 4 correspondences (fewer: success = false).
  HomographyResult Estimate(std::span<const Eigen::Vector2d> x1,
                            std::span<const Eigen::Vector2d> x2) const;

  const HomographyEstimatorOptions& options() const { return options_; }

 private:
  HomographyEstimatorOptions options_;
};

// Hartley-normalised DLT on n >= 4 correspondences (least squares when n > 4). Returns false
// when the points are degenerate (collinear, coincident).
bool HomographyDlt(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                   Eigen::Matrix3d* H);

// The 4 residuals of one correspondence, forward pi(H x1) - x2 then backward pi(H^-1 x2) - x1,
// and optionally their Jacobian with respect to the entries of H (row-major, 9 columns).
// Returns false when a point maps to infinity or H is singular.
bool SymmetricTransferResiduals(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1,
                                const Eigen::Vector2d& x2, Eigen::Vector4d* residuals,
                                Eigen::Matrix<double, 4, 9>* J_r_h = nullptr);

// Levenberg–Marquardt on the summed squared symmetric transfer error of the given
// correspondences, starting at *H. Returns the final RMS error (of the 4-vectors / sqrt 2).
double RefineHomography(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                        int max_iterations, Eigen::Matrix3d* H);

}  // namespace mavis::vo
