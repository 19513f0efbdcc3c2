#pragma once

// Homography: the plane-induced map x2 ~ H x1 between normalised image coordinates, robust to
// outliers, and its decomposition into motion and plane. Moved here from vo so that slam
// (initialisation model selection), recon and vo share one solver.
//
// Estimation: Hartley-normalised 4-point DLT inside Ransac (ransac.h: MSAC, seeded, adaptive;
// no local optimisation), then the DLT on all inliers with Levenberg-Marquardt on the symmetric
// transfer error, repeated while it lowers the MSAC cost, then the refined inlier set.
// Deterministic: the same points and seed give the same H and inliers.
// H is returned with unit Frobenius norm and positive H(2,2). For calibrated (normalised)
// coordinates H = R_2_1 + t_2_1 n_1^T / d_1, where the plane is n_1^T X_1 = d_1 in camera 1.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"

namespace mavis {

struct HomographyEstimatorOptions {
  // A point is an inlier when its symmetric transfer error
  // sqrt((|pi(H x1) - x2|^2 + |pi(H^-1 x2) - x1|^2) / 2) is at most this (point units).
  double inlier_threshold = 0.01;
  double confidence = 0.999;
  int min_iterations = 5;
  int max_iterations = 300;
  int max_refine_iterations = 10;  // LM; 0 keeps the DLT of the inliers
  std::uint64_t seed = 1;

  void Check() const;
};

struct HomographyResult {
  bool success = false;
  std::string message;
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  std::vector<char> inlier_mask;
  int num_inliers = 0;
  int num_iterations = 0;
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

// Symmetric transfer error squared of one correspondence, the mean of the forward and backward
// squared distances (point units squared); infinity when a point maps to infinity.
double SymmetricTransferErrorSquared(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1,
                                     const Eigen::Vector2d& x2);

// The 4 residuals of one correspondence, forward pi(H x1) - x2 then backward pi(H^-1 x2) - x1,
// and optionally their Jacobian with respect to the entries of H (row-major, 9 columns).
// Returns false when a point maps to infinity or H is singular.
bool SymmetricTransferResiduals(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1,
                                const Eigen::Vector2d& x2, Eigen::Vector4d* residuals,
                                Eigen::Matrix<double, 4, 9>* J_r_h = nullptr);

// Levenberg-Marquardt on the summed squared symmetric transfer error of the given
// correspondences, starting at *H. Returns the final RMS error (of the 4-vectors / sqrt 2).
double RefineHomography(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                        int max_iterations, Eigen::Matrix3d* H);

// The motions (R, t/d, n) of a calibrated homography H ~ R_2_1 + t_2_1 n_1^T / d_1, by the SVD
// construction of Ma, Soatto, Kosecka and Sastry (An Invitation to 3-D Vision, sec. 5.3.3;
// equivalent to Faugeras' and Malis-Vargas'). The plane is n_1^T X_1 = d_1 > 0 in camera 1,
// so normal_1 points from camera 1 toward the plane. Of the up to 8 candidates (both signs of
// H, four motions each) those that are not rigid motions or put the plane behind camera 1 are
// removed: without points, "behind" means the optical axis does not meet the plane in front
// (n_z <= 0); with the (inlier) points x1 of camera 1, at least 90 % of them must see the plane
// in front of camera 1 (n^T x1 > 0) and lie in front of camera 2. Typically 2 remain (4 without
// points);
// telling those apart needs triangulation (EstimateTwoViewGeometry does it). A pure rotation
// (t = 0) gives one motion with translation 0 and normal_1 = z. Empty when H is not finite or
// rank-deficient.
struct HomographyMotion {
  SE3d T_2_1;  // translation is t_2_1 / d_1
  Eigen::Vector3d normal_1 = Eigen::Vector3d::UnitZ();
};
std::vector<HomographyMotion> DecomposeHomography(const Eigen::Matrix3d& H,
                                                  std::span<const Eigen::Vector2d> x1 = {});

}  // namespace mavis
