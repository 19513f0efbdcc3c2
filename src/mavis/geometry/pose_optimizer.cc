#include "mavis/geometry/pose_optimizer.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <Eigen/Cholesky>

#include "mavis/base/errors.h"

namespace mavis {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Points closer to the image plane than this (metres, camera z) have no usable projection.
constexpr double kMinDepth = 1e-6;
// Whitened error given to a point behind the camera while a solve runs: it keeps the cost
// comparable between iterations (the active set never changes inside a solve).
constexpr double kBehindCameraError = 1e3;
// A step whose Mahalanobis length (delta^T H delta, whitened) is below this square, 1e-3 sigma,
// ends a solve: Gauss-Newton converges quadratically and IRLS linearly with a rate well below
// one, so what remains is far below the estimate's uncertainty.
constexpr double kConvergedStepSquared = 1e-6;
// A relative cost decrease this small ends a solve as well (noisy data: linear convergence).
constexpr double kConvergedCost = 1e-10;

struct ObservationCache {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

// Projection of T p (T = (R, t)) and its Jacobian for the right perturbation T Exp(d):
// T Exp(d) p = R (p + rho + phi x p) + t to first order, so dp_c/drho = R, dp_c/dphi = -R [p]x.
// False when p is not in front of the camera.
inline bool ProjectWithJacobian(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                const Eigen::Vector3d& p, Eigen::Vector2d* uv,
                                Eigen::Matrix<double, 2, 6>* J) {
  const Eigen::Vector3d pc = R * p + t;
  if (pc.z() < kMinDepth) return false;
  const double inv_z = 1.0 / pc.z();
  const double u = pc.x() * inv_z;
  const double v = pc.y() * inv_z;
  *uv << u, v;
  // d(u, v)/dp_c = 1/z [1 0 -u; 0 1 -v].
  Eigen::Matrix<double, 2, 3> Jp;
  Jp << inv_z, 0.0, -inv_z * u, 0.0, inv_z, -inv_z * v;
  const Eigen::Matrix<double, 2, 3> JpR = Jp * R;
  J->leftCols<3>() = JpR;
  // Row r of -JpR [p]x is (p x r)^T: two cross products instead of a 3x3 product.
  J->block<1, 3>(0, 3) = p.cross(JpR.row(0).transpose()).transpose();
  J->block<1, 3>(1, 3) = p.cross(JpR.row(1).transpose()).transpose();
  return true;
}

// Huber cost of a squared whitened error, scaled so that it equals e^2 inside the threshold.
inline double HuberCost(double e2, double k) {
  if (e2 <= k * k) return e2;
  return 2.0 * k * std::sqrt(e2) - k * k;
}

// Normal equations of the active observations at T, with Huber IRLS weights (or unit weights
// for the information matrix). Returns the robust cost.
double Linearize(const SE3d& T, std::span<const PoseObservation> observations,
                 const std::vector<char>& active, double focal_px, double huber, bool robust,
                 Matrix6d* H, Vector6d* g) {
  const Eigen::Matrix3d R = T.rotation().matrix();
  const Eigen::Vector3d& t = T.translation();
  Matrix6d h = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  double cost = 0.0;
  const std::size_t n = observations.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const PoseObservation& obs = observations[i];
    const double s = focal_px / obs.sigma_px;
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 6> J;
    if (!ProjectWithJacobian(R, t, obs.point_world, &uv, &J)) {
      cost += HuberCost(kBehindCameraError * kBehindCameraError, huber);
      continue;
    }
    const double du = uv.x() - obs.x_normalized.x();
    const double dv = uv.y() - obs.x_normalized.y();
    const double e2 = s * s * (du * du + dv * dv);
    double w = 1.0;
    if (robust && e2 > huber * huber) w = huber / std::sqrt(e2);
    cost += robust ? HuberCost(e2, huber) : e2;
    // Upper triangle only, weight and pixel scale folded into one factor: this loop is most of
    // the cost of a tracked frame.
    const double ws2 = w * s * s;
    for (int c = 0; c < 6; ++c) {
      const double a0 = ws2 * J(0, c);
      const double a1 = ws2 * J(1, c);
      for (int r = 0; r <= c; ++r) h(r, c) += a0 * J(0, r) + a1 * J(1, r);
      b(c) += a0 * du + a1 * dv;
    }
  }
  h.triangularView<Eigen::StrictlyLower>() = h.transpose();
  *H = h;
  *g = b;
  return cost;
}

// Classifies every observation at T; returns the number of inliers.
int Classify(const SE3d& T, std::span<const PoseObservation> observations, double focal_px,
             double outlier, std::vector<char>* inlier, std::vector<double>* errors_px) {
  const Eigen::Matrix3d R = T.rotation().matrix();
  int num_inliers = 0;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const PoseObservation& obs = observations[i];
    const Eigen::Vector3d pc = R * obs.point_world + T.translation();
    if (pc.z() < kMinDepth) {
      (*errors_px)[i] = std::numeric_limits<double>::infinity();
      (*inlier)[i] = 0;
      continue;
    }
    const double e = focal_px * (pc.head<2>() / pc.z() - obs.x_normalized).norm();
    (*errors_px)[i] = e;
    (*inlier)[i] = e <= outlier * obs.sigma_px ? 1 : 0;
    num_inliers += (*inlier)[i];
  }
  return num_inliers;
}

// One Levenberg-Marquardt solve over a fixed active set. Returns the number of iterations.
int Solve(std::span<const PoseObservation> observations, const std::vector<char>& active,
          const PoseOptimizerOptions& options, SE3d* T) {
  Matrix6d H;
  Vector6d g;
  double cost =
      Linearize(*T, observations, active, options.focal_px, options.huber_px, true, &H, &g);
  double lambda = 1e-6;
  int iterations = 0;
  while (iterations < options.max_iterations) {
    ++iterations;
    Matrix6d A = H;
    // Marquardt's scaling keeps the damping invariant to the units of rho and phi.
    A.diagonal() += lambda * H.diagonal().cwiseMax(1e-12);
    const Eigen::LDLT<Matrix6d> ldlt(A);
    const Vector6d delta = -ldlt.solve(g);
    if (ldlt.info() != Eigen::Success || !delta.allFinite()) {
      lambda *= 10.0;
      if (lambda > 1e8) break;
      continue;
    }
    const SE3d T_new = *T * SE3d::Exp(delta);
    // A converged step is taken without re-linearising: the caller classifies at T next.
    if (delta.dot(H * delta) < kConvergedStepSquared) {
      *T = T_new;
      break;
    }
    Matrix6d H_new;
    Vector6d g_new;
    const double cost_new = Linearize(T_new, observations, active, options.focal_px,
                                      options.huber_px, true, &H_new, &g_new);
    if (cost_new <= cost) {
      *T = T_new;
      H = H_new;
      g = g_new;
      const bool stalled = cost - cost_new <= kConvergedCost * cost;
      cost = cost_new;
      lambda = std::max(lambda * 0.1, 1e-9);
      if (stalled) break;
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) break;
    }
  }
  return iterations;
}

}  // namespace

Eigen::Matrix<double, 2, 6> ProjectionJacobianRight(const SE3d& T_cam_world,
                                                    const Eigen::Vector3d& point_world) {
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 6> J;
  const bool in_front = ProjectWithJacobian(T_cam_world.rotation().matrix(),
                                            T_cam_world.translation(), point_world, &uv, &J);
  MAVIS_CHECK(in_front, "point is behind the camera");
  return J;
}

void PoseOptimizerOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(focal_px, 0.0);
  MAVIS_CHECK_OPTION_GT(huber_px, 0.0);
  MAVIS_CHECK_OPTION_GT(outlier_px, 0.0);
  MAVIS_CHECK_OPTION_GE(outlier_rounds, 0);
  MAVIS_CHECK_OPTION_GT(max_iterations, 0);
  MAVIS_CHECK_OPTION_GE(min_inliers, 3);
}

PoseOptimizerResult OptimizePose(const SE3d& T_cam_world_initial,
                                 std::span<const PoseObservation> observations,
                                 const PoseOptimizerOptions& options) {
  options.Check();
  MAVIS_CHECK(T_cam_world_initial.translation().allFinite() &&
                  T_cam_world_initial.rotation().quaternion().coeffs().allFinite(),
              "initial pose is not finite");
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const PoseObservation& obs = observations[i];
    MAVIS_CHECK(obs.x_normalized.allFinite() && obs.point_world.allFinite(),
                "observation {} is not finite", i);
    MAVIS_CHECK(obs.sigma_px > 0.0 && std::isfinite(obs.sigma_px),
                "observation {} has sigma_px = {}", i, obs.sigma_px);
  }

  const std::size_t n = observations.size();
  PoseOptimizerResult result;
  result.T_cam_world = T_cam_world_initial;
  result.inlier_mask.assign(n, 1);
  result.errors_px.assign(n, 0.0);
  if (static_cast<int>(n) < options.min_inliers) {
    Classify(result.T_cam_world, observations, options.focal_px, options.outlier_px,
             &result.inlier_mask, &result.errors_px);
    result.message = fmt::format("{} observations, need {}", n, options.min_inliers);
    return result;
  }

  // Every observation takes part in the first solve (those behind the camera add a constant);
  // each later round solves on the inliers of the previous one, which may bring some back.
  std::vector<char> active(n, 1);
  std::vector<char> classified(n, 1);
  SE3d T = T_cam_world_initial;
  int num_inliers = 0;
  for (int round = 0; round <= options.outlier_rounds; ++round) {
    result.num_iterations += Solve(observations, active, options, &T);
    num_inliers = Classify(T, observations, options.focal_px, options.outlier_px, &classified,
                           &result.errors_px);
    // The same set again would give the same solution.
    const bool unchanged = classified == active;
    active.swap(classified);
    if (unchanged || num_inliers < options.min_inliers) break;
  }
  result.T_cam_world = T;
  result.inlier_mask = active;
  result.num_inliers = num_inliers;
  if (num_inliers < options.min_inliers) {
    result.message = fmt::format("{} inliers of {}, need {}", num_inliers, n, options.min_inliers);
    return result;
  }

  double sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (active[i]) sum_sq += result.errors_px[i] * result.errors_px[i];
  }
  result.rms_error_px = std::sqrt(sum_sq / num_inliers);

  // Unit weights: on Gaussian inliers this is the Cramer-Rao bound, which the Huber weights
  // (below one for the tail of the inliers) would only inflate.
  Matrix6d H;
  Vector6d g;
  Linearize(T, observations, active, options.focal_px, options.huber_px, false, &H, &g);
  const Eigen::LDLT<Matrix6d> ldlt(H);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      ldlt.vectorD().minCoeff() <= 1e-12 * ldlt.vectorD().maxCoeff()) {
    result.message = "information matrix is singular (points in a degenerate configuration)";
    return result;
  }
  result.covariance = ldlt.solve(Matrix6d::Identity());
  result.covariance = 0.5 * (result.covariance + result.covariance.transpose()).eval();
  result.success = true;
  return result;
}

}  // namespace mavis
