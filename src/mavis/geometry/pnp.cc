#include "mavis/geometry/pnp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "mavis/base/errors.h"
#include "mavis/geometry/pose_optimizer.h"

namespace mavis {
namespace {

// Polynomials in u as coefficient arrays, lowest degree first.
template <int A, int B>
std::array<double, A + B - 1> Mul(const std::array<double, A>& a, const std::array<double, B>& b) {
  std::array<double, A + B - 1> out{};
  for (int i = 0; i < A; ++i) {
    for (int j = 0; j < B; ++j) out[i + j] += a[i] * b[j];
  }
  return out;
}

double Evaluate(const std::array<double, 5>& p, double u) {
  double v = 0.0;
  for (int k = 4; k >= 0; --k) v = v * u + p[k];
  return v;
}

// Real roots of a polynomial of degree <= 4 (companion matrix, then Newton polish).
std::vector<double> RealRoots(const std::array<double, 5>& p) {
  std::vector<double> roots;
  const double scale =
      std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2]), std::abs(p[3]), std::abs(p[4])});
  if (!(scale > 0.0)) return roots;
  int degree = 4;
  while (degree > 0 && std::abs(p[degree]) <= 1e-14 * scale) --degree;
  if (degree == 0) return roots;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(degree, degree);
  for (int k = 0; k < degree; ++k) C(0, k) = -p[degree - 1 - k] / p[degree];
  for (int k = 1; k < degree; ++k) C(k, k - 1) = 1.0;
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(C, /*computeEigenvectors=*/false);
  if (eig.info() != Eigen::Success) return roots;
  for (int k = 0; k < degree; ++k) {
    const std::complex<double> z = eig.eigenvalues()(k);
    if (std::abs(z.imag()) > 1e-6 * (1.0 + std::abs(z.real()))) continue;
    double u = z.real();
    for (int it = 0; it < 3; ++it) {
      double d = 0.0;
      for (int j = 4; j >= 1; --j) d = d * u + j * p[j];
      if (d == 0.0) break;
      u -= Evaluate(p, u) / d;
    }
    roots.push_back(u);
  }
  return roots;
}

// Rigid T with p_cam = T * p_world for three exact (or nearly exact) pairs (Kabsch).
bool AlignThree(const std::array<Eigen::Vector3d, 3>& p_world,
                const std::array<Eigen::Vector3d, 3>& p_cam, SE3d* T) {
  const Eigen::Vector3d cw = (p_world[0] + p_world[1] + p_world[2]) / 3.0;
  const Eigen::Vector3d cc = (p_cam[0] + p_cam[1] + p_cam[2]) / 3.0;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) S += (p_cam[i] - cc) * (p_world[i] - cw).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  if (!R.allFinite()) return false;
  *T = SE3d(SO3d::FromMatrix(R), cc - R * cw);
  return true;
}

class PnpRansacEstimator {
 public:
  using Model = SE3d;
  static constexpr int kMinSamples = 3;

  PnpRansacEstimator(std::span<const Eigen::Vector2d> x, std::span<const Eigen::Vector3d> X,
                     double focal_px, double max_error_px)
      : x_(x), X_(X), focal_px_(focal_px), max_error_px_(max_error_px) {}

  int NumData() const { return static_cast<int>(x_.size()); }

  void EstimateMinimal(std::span<const int> sample, std::vector<Model>* models) const {
    std::array<Eigen::Vector3d, 3> bearings, points;
    for (int k = 0; k < 3; ++k) {
      bearings[k] = x_[sample[k]].homogeneous();
      points[k] = X_[sample[k]];
    }
    *models = SolveP3P(bearings, points);
  }

  double SquaredResidual(const Model& T, int i) const {
    const Eigen::Vector3d p = T * X_[i];
    if (!(p.z() > 1e-9)) return std::numeric_limits<double>::infinity();
    return focal_px_ * focal_px_ * (p.hnormalized() - x_[i]).squaredNorm();
  }

  bool Refine(std::span<const int> inliers, Model* T) const {
    std::vector<PoseObservation> observations;
    observations.reserve(inliers.size());
    for (const int i : inliers) observations.push_back({x_[i], X_[i], 1.0});
    PoseOptimizerOptions options;
    options.focal_px = focal_px_;
    options.huber_px = max_error_px_;
    options.outlier_px = max_error_px_;
    options.outlier_rounds = 0;
    options.max_iterations = 5;
    options.min_inliers = 4;
    const PoseOptimizerResult r = OptimizePose(*T, observations, options);
    if (!r.success) return false;
    *T = r.T_cam_world;
    return true;
  }

 private:
  std::span<const Eigen::Vector2d> x_;
  std::span<const Eigen::Vector3d> X_;
  double focal_px_ = 1.0;
  double max_error_px_ = 1.0;
};

}  // namespace

std::vector<SE3d> SolveP3P(const std::array<Eigen::Vector3d, 3>& bearings,
                           const std::array<Eigen::Vector3d, 3>& points_world) {
  std::vector<SE3d> poses;
  std::array<Eigen::Vector3d, 3> y;
  for (int i = 0; i < 3; ++i) {
    const double norm = bearings[i].norm();
    if (!(norm > 0.0) || !bearings[i].allFinite() || !points_world[i].allFinite()) return poses;
    y[i] = bearings[i] / norm;
  }
  const Eigen::Vector3d& X1 = points_world[0];
  const Eigen::Vector3d& X2 = points_world[1];
  const Eigen::Vector3d& X3 = points_world[2];
  const double a12 = (X1 - X2).squaredNorm(), a13 = (X1 - X3).squaredNorm(),
               a23 = (X2 - X3).squaredNorm();
  const double scale = std::max({a12, a13, a23});
  // Collinear world points leave the rotation about their line free.
  if (!(scale > 0.0) || (X2 - X1).cross(X3 - X1).squaredNorm() <= 1e-20 * scale * scale) {
    return poses;
  }
  const double c12 = y[0].dot(y[1]), c13 = y[0].dot(y[2]), c23 = y[1].dot(y[2]);
  // Depths l2 = u l1, l3 = v l1 in the three cosine-law equations (Grunert); eliminating l1
  // gives two conics in (u, v) whose difference is linear in v, hence a quartic in u.
  const double p2 = -a12, p1 = 2.0 * a12 * c13;
  const std::array<double, 3> p0 = {a13 - a12, -2.0 * a13 * c12, a13};
  const std::array<double, 3> q0 = {a23, -2.0 * a23 * c12, a23 - a12};
  const std::array<double, 3> N = {q0[0] - p0[0], q0[1] - p0[1], q0[2] - p0[2]};
  const std::array<double, 2> D = {2.0 * a12 * c13, -2.0 * a12 * c23};  // p1 - q1(u)
  const auto NN = Mul<3, 3>(N, N);
  const auto ND = Mul<3, 2>(N, D);
  const auto DD = Mul<2, 2>(D, D);
  const auto p0DD = Mul<3, 3>(p0, DD);
  std::array<double, 5> quartic{};
  for (int k = 0; k < 5; ++k) {
    quartic[k] = p2 * NN[k] + p0DD[k] + (k < 4 ? p1 * ND[k] : 0.0);
  }
  for (const double u : RealRoots(quartic)) {
    const double d = D[0] + D[1] * u;
    if (!(u > 0.0) || std::abs(d) < 1e-12 * a12) continue;
    const double v = (N[0] + N[1] * u + N[2] * u * u) / d;
    const double den = 1.0 + u * u - 2.0 * c12 * u;
    if (!(v > 0.0) || !(den > 0.0)) continue;
    Eigen::Vector3d l;
    l(0) = std::sqrt(a12 / den);
    l(1) = u * l(0);
    l(2) = v * l(0);
    // Newton on the three cosine-law equations removes the round-off of the quartic.
    for (int it = 0; it < 3; ++it) {
      const Eigen::Vector3d r(l(0) * l(0) + l(1) * l(1) - 2.0 * c12 * l(0) * l(1) - a12,
                              l(0) * l(0) + l(2) * l(2) - 2.0 * c13 * l(0) * l(2) - a13,
                              l(1) * l(1) + l(2) * l(2) - 2.0 * c23 * l(1) * l(2) - a23);
      Eigen::Matrix3d J;
      J << 2.0 * l(0) - 2.0 * c12 * l(1), 2.0 * l(1) - 2.0 * c12 * l(0), 0.0,
          2.0 * l(0) - 2.0 * c13 * l(2), 0.0, 2.0 * l(2) - 2.0 * c13 * l(0), 0.0,
          2.0 * l(1) - 2.0 * c23 * l(2), 2.0 * l(2) - 2.0 * c23 * l(1);
      const Eigen::Vector3d step = J.fullPivLu().solve(r);
      if (!step.allFinite()) break;
      l -= step;
    }
    if (!(l.minCoeff() > 0.0)) continue;
    SE3d T;
    if (!AlignThree(points_world, {l(0) * y[0], l(1) * y[1], l(2) * y[2]}, &T)) continue;
    bool duplicate = false;
    for (const SE3d& other : poses) {
      duplicate |= (other.inverse() * T).Log().norm() < 1e-9;
    }
    if (!duplicate) poses.push_back(T);
  }
  return poses;
}

void PnpOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(focal_px, 0.0);
  MAVIS_CHECK_OPTION_GT(max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_inliers, 4);
  ransac.Check();
}

PnpResult EstimatePnp(std::span<const Eigen::Vector2d> x_normalized,
                      std::span<const Eigen::Vector3d> points_world, const PnpOptions& options) {
  options.Check();
  MAVIS_CHECK(x_normalized.size() == points_world.size(), "{} vs {} points", x_normalized.size(),
              points_world.size());
  PnpResult result;
  const int n = static_cast<int>(x_normalized.size());
  result.inlier_mask.assign(x_normalized.size(), 0);
  if (n < 4) {
    result.message = fmt::format("{} correspondences, need 4", n);
    return result;
  }
  for (int i = 0; i < n; ++i) {
    if (!x_normalized[i].allFinite() || !points_world[i].allFinite()) {
      result.message = fmt::format("correspondence {} is not finite", i);
      return result;
    }
  }
  const PnpRansacEstimator estimator(x_normalized, points_world, options.focal_px,
                                     options.max_error_px);
  RansacOptions ransac = options.ransac;
  ransac.threshold = options.max_error_px;
  const RansacResult<SE3d> consensus = Ransac(estimator, ransac);
  result.num_iterations = consensus.num_iterations;
  if (!consensus.success) {
    result.message = consensus.message;
    return result;
  }
  SE3d T = consensus.model;
  if (options.refine) {
    std::vector<PoseObservation> observations;
    for (int i = 0; i < n; ++i) {
      if (consensus.inlier_mask[i]) observations.push_back({x_normalized[i], points_world[i], 1.0});
    }
    PoseOptimizerOptions refine;
    refine.focal_px = options.focal_px;
    refine.huber_px = std::min(refine.huber_px, options.max_error_px);
    refine.outlier_px = options.max_error_px;
    refine.min_inliers = std::min(refine.min_inliers, options.min_inliers);
    const PoseOptimizerResult r = OptimizePose(T, observations, refine);
    if (r.success) T = r.T_cam_world;
  }
  const double threshold2 = options.max_error_px * options.max_error_px;
  double sum2 = 0.0;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    const double e2 = estimator.SquaredResidual(T, i);
    if (e2 <= threshold2) {
      result.inlier_mask[i] = 1;
      sum2 += e2;
      ++count;
    }
  }
  result.T_cam_world = T;
  result.num_inliers = count;
  result.rms_error_px = count > 0 ? std::sqrt(sum2 / count) : 0.0;
  if (count < options.min_inliers) {
    result.message = fmt::format("{} inliers of {}, need {}", count, n, options.min_inliers);
    return result;
  }
  result.success = true;
  return result;
}

}  // namespace mavis
