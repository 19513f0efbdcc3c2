#include "mavis/vo/planar_translation.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "mavis/base/errors.h"

namespace mavis::vo {
namespace {

constexpr double kMinDepth = 1e-6;  // of R x1 + s t, normalised: behind-camera guard

struct PlanePoint {
  Eigen::Vector3d y;   // R x1
  double s = 0.0;      // n^T x1 / d, inverse depth of the point in camera 1
  Eigen::Vector2d x2;  // observation in camera 2
};

// The points that enter a solve: selected, and on rays that hit the plane in front.
std::vector<PlanePoint> Gather(std::span<const Eigen::Vector2d> x1,
                               std::span<const Eigen::Vector2d> x2, const PlaneMotionPrior& prior,
                               std::span<const char> use, std::vector<int>* index) {
  MAVIS_CHECK(x1.size() == x2.size(), "{} vs {} points", x1.size(), x2.size());
  MAVIS_CHECK(use.empty() || use.size() == x1.size(), "mask of {} for {} points", use.size(),
              x1.size());
  MAVIS_CHECK(prior.d_m > 0.0 && std::isfinite(prior.d_m), "plane distance {} m", prior.d_m);
  std::vector<PlanePoint> points;
  points.reserve(x1.size());
  index->clear();
  for (size_t i = 0; i < x1.size(); ++i) {
    if (!use.empty() && !use[i]) continue;
    const Eigen::Vector3d ray = x1[i].homogeneous();
    const double s = prior.n_c1.dot(ray) / prior.d_m;
    if (!(s > 0.0)) continue;
    points.push_back({prior.R_c2_c1 * ray, s, x2[i]});
    index->push_back(static_cast<int>(i));
  }
  return points;
}

Eigen::Matrix<double, 2, 3> ProjectionJacobian(const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 2, 3> J;
  const double iz = 1.0 / p.z();
  J << iz, 0.0, -p.x() * iz * iz, 0.0, iz, -p.y() * iz * iz;
  return J;
}

// Residuals, RMS, covariance and conditioning of the reprojection model at t.
TranslationEstimate Finish(const Eigen::Vector3d& t, std::span<const Eigen::Vector2d> x1,
                           std::span<const Eigen::Vector2d> x2, const PlaneMotionPrior& prior,
                           std::span<const char> use, const TranslationSolveOptions& options) {
  TranslationEstimate out;
  out.t_c2_c1 = t;
  out.residuals.assign(x1.size(), std::numeric_limits<double>::infinity());
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  double sum2 = 0.0;
  int used = 0;
  for (size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d ray = x1[i].homogeneous();
    const double s = prior.n_c1.dot(ray) / prior.d_m;
    if (!(s > 0.0)) continue;
    const Eigen::Vector3d p = prior.R_c2_c1 * ray + s * t;
    if (p.z() < kMinDepth) continue;
    out.residuals[i] = (p.hnormalized() - x2[i]).norm();
    if (!use.empty() && !use[i]) continue;
    const Eigen::Matrix<double, 2, 3> J = ProjectionJacobian(p) * s;
    info.noalias() += J.transpose() * J;
    sum2 += out.residuals[i] * out.residuals[i];
    ++used;
  }
  out.num_points = used;
  if (used < 2) {
    out.message = fmt::format("{} usable points, need 2", used);
    return out;
  }
  out.rms_residual = std::sqrt(sum2 / used);
  const double dof = std::max(1, 2 * used - 3);
  const double sigma2 = std::max(sum2 / dof, options.min_sigma * options.min_sigma);
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(info);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) {
    out.message = "translation not observable from these points";
    return out;
  }
  const Eigen::Matrix3d info_inverse = ldlt.solve(Eigen::Matrix3d::Identity());
  out.cov_t = sigma2 * info_inverse;
  // Conditioning of the in-plane motion with t along the normal marginalised out (a cluster
  // of points confounds sideways motion with motion along the axis).
  const Eigen::Vector3d n = prior.n_c1.normalized();
  const Eigen::Vector3d a = n.unitOrthogonal();
  const Eigen::Vector3d b = n.cross(a);
  Eigen::Matrix<double, 3, 2> P;
  P << a, b;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(P.transpose() * info_inverse * P);
  const Eigen::Vector2d c = eig.eigenvalues();
  out.plane_conditioning = c(1) > 0.0 ? std::sqrt(std::max(0.0, c(0)) / c(1)) : 0.0;
  out.success = t.allFinite();
  if (!out.success) out.message = "non-finite translation";
  return out;
}

}  // namespace

void TranslationSolveOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(gauss_newton_iterations, 0);
  MAVIS_CHECK_OPTION_GT(min_sigma, 0.0);
}

TranslationEstimate SolvePlanarTranslation(std::span<const Eigen::Vector2d> x1,
                                           std::span<const Eigen::Vector2d> x2,
                                           const PlaneMotionPrior& prior, std::span<const char> use,
                                           const TranslationSolveOptions& options) {
  std::vector<int> index;
  const std::vector<PlanePoint> points = Gather(x1, x2, prior, use, &index);
  if (points.size() < 2) {
    TranslationEstimate out;
    out.residuals.assign(x1.size(), std::numeric_limits<double>::infinity());
    out.message = fmt::format("{} points on the plane, need 2", points.size());
    return out;
  }
  // Linear: x2 (y_z + s t_z) = y_x + s t_x, likewise for y; 2 equations per point.
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (const PlanePoint& p : points) {
    Eigen::Matrix<double, 2, 3> A;
    A << p.s, 0.0, -p.s * p.x2.x(), 0.0, p.s, -p.s * p.x2.y();
    const Eigen::Vector2d b(p.x2.x() * p.y.z() - p.y.x(), p.x2.y() * p.y.z() - p.y.y());
    AtA.noalias() += A.transpose() * A;
    Atb.noalias() += A.transpose() * b;
  }
  Eigen::Vector3d t = AtA.ldlt().solve(Atb);
  // Gauss–Newton on the reprojection error (the linear equations weight points by depth).
  for (int it = 0; it < options.gauss_newton_iterations && t.allFinite(); ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (const PlanePoint& p : points) {
      const Eigen::Vector3d q = p.y + p.s * t;
      if (q.z() < kMinDepth) continue;
      const Eigen::Matrix<double, 2, 3> J = ProjectionJacobian(q) * p.s;
      const Eigen::Vector2d r = q.hnormalized() - p.x2;
      JtJ.noalias() += J.transpose() * J;
      Jtr.noalias() += J.transpose() * r;
    }
    const Eigen::Vector3d delta = JtJ.ldlt().solve(-Jtr);
    if (!delta.allFinite()) break;
    t += delta;
    if (delta.norm() <= 1e-15 * (1.0 + t.norm())) break;
  }
  return Finish(t, x1, x2, prior, use, options);
}

TranslationEstimate TranslationFromHomography(const Eigen::Matrix3d& H,
                                              std::span<const Eigen::Vector2d> x1,
                                              std::span<const Eigen::Vector2d> x2,
                                              const PlaneMotionPrior& prior,
                                              std::span<const char> use,
                                              const TranslationSolveOptions& options) {
  MAVIS_CHECK(prior.d_m > 0.0, "plane distance {} m", prior.d_m);
  // lambda H_ij - (n_j / d) t_i = R_ij for the 9 entries; unknowns (lambda, t).
  Eigen::Matrix<double, 9, 4> A = Eigen::Matrix<double, 9, 4>::Zero();
  Eigen::Matrix<double, 9, 1> b;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int row = 3 * i + j;
      A(row, 0) = H(i, j);
      A(row, 1 + i) = -prior.n_c1(j) / prior.d_m;
      b(row) = prior.R_c2_c1(i, j);
    }
  }
  const Eigen::Vector4d x = A.colPivHouseholderQr().solve(b);
  return Finish(x.tail<3>(), x1, x2, prior, use, options);
}

TranslationEstimate SolveDifferentialFlow(std::span<const Eigen::Vector2d> x1,
                                          std::span<const Eigen::Vector2d> x2,
                                          const PlaneMotionPrior& prior, std::span<const char> use,
                                          const TranslationSolveOptions& options) {
  std::vector<int> index;
  const std::vector<PlanePoint> points = Gather(x1, x2, prior, use, &index);
  if (points.size() < 2) {
    TranslationEstimate out;
    out.residuals.assign(x1.size(), std::numeric_limits<double>::infinity());
    out.message = fmt::format("{} points on the plane, need 2", points.size());
    return out;
  }
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (const PlanePoint& p : points) {
    if (p.y.z() < kMinDepth) continue;
    // Rotational flow from the gyro is removed exactly; the translational flow is first order.
    const Eigen::Vector2d derotated = p.x2 - p.y.hnormalized();
    const Eigen::Matrix<double, 2, 3> A = ProjectionJacobian(p.y) * p.s;
    AtA.noalias() += A.transpose() * A;
    Atb.noalias() += A.transpose() * derotated;
  }
  return Finish(AtA.ldlt().solve(Atb), x1, x2, prior, use, options);
}

}  // namespace mavis::vo
