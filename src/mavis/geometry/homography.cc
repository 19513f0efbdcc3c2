#include "mavis/geometry/homography.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "mavis/base/errors.h"
#include "mavis/geometry/ransac.h"

namespace mavis {
namespace {

// Hartley's isotropic normalisation: centroid to the origin, mean distance sqrt(2).
Eigen::Matrix3d NormalisingTransform(std::span<const Eigen::Vector2d> x) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : x) centroid += p;
  centroid /= static_cast<double>(x.size());
  double mean_distance = 0.0;
  for (const Eigen::Vector2d& p : x) mean_distance += (p - centroid).norm();
  mean_distance /= static_cast<double>(x.size());
  const double s = mean_distance > 0.0 ? std::sqrt(2.0) / mean_distance : 1.0;
  Eigen::Matrix3d T;
  T << s, 0.0, -s * centroid.x(), 0.0, s, -s * centroid.y(), 0.0, 0.0, 1.0;
  return T;
}

Eigen::Vector2d Apply(const Eigen::Matrix3d& T, const Eigen::Vector2d& p) {
  return (T * p.homogeneous()).hnormalized();
}

double Cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Any three of the four (normalised, O(1)) points nearly collinear.
bool DegenerateSample(const std::array<Eigen::Vector2d, 4>& p) {
  constexpr double kMinArea = 1e-6;
  for (int skip = 0; skip < 4; ++skip) {
    std::array<int, 3> idx{};
    for (int i = 0, k = 0; i < 4; ++i) {
      if (i != skip) idx[k++] = i;
    }
    if (std::abs(Cross2(p[idx[1]] - p[idx[0]], p[idx[2]] - p[idx[0]])) < kMinArea) return true;
  }
  return false;
}

void DltRows(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
             Eigen::Matrix<double, 2, 9>* rows) {
  const double x = a.x(), y = a.y(), u = b.x(), v = b.y();
  *rows << -x, -y, -1.0, 0.0, 0.0, 0.0, u * x, u * y, u, 0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y,
      v;
}

Eigen::Matrix3d FromRowMajor(const Eigen::Matrix<double, 9, 1>& h) {
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  return H;
}

// The minimal solve in normalised coordinates with h9 = 1: an 8x8 linear system (fast; a
// homography of the normalised points with h9 = 0 would send their centroid to infinity).
bool MinimalDlt(const std::array<Eigen::Vector2d, 4>& a, const std::array<Eigen::Vector2d, 4>& b,
                Eigen::Matrix3d* H) {
  Eigen::Matrix<double, 8, 8> A;
  Eigen::Matrix<double, 8, 1> rhs;
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix<double, 2, 9> rows;
    DltRows(a[i], b[i], &rows);
    A.middleRows<2>(2 * i) = rows.leftCols<8>();
    rhs.segment<2>(2 * i) = -rows.col(8);
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(A);
  if (!lu.isInvertible()) return false;
  Eigen::Matrix<double, 9, 1> h;
  h.head<8>() = lu.solve(rhs);
  h(8) = 1.0;
  if (!h.allFinite()) return false;
  *H = FromRowMajor(h);
  return true;
}

Eigen::Matrix3d Normalise(const Eigen::Matrix3d& H) {
  Eigen::Matrix3d out = H / H.norm();
  if (out(2, 2) < 0.0) out = -out;
  return out;
}

// Squared symmetric transfer error (mean of forward and backward), or infinity.
double SquaredError(const Eigen::Matrix3d& H, const Eigen::Matrix3d& H_inv,
                    const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  const Eigen::Vector3d p = H * x1.homogeneous();
  const Eigen::Vector3d q = H_inv * x2.homogeneous();
  if (std::abs(p.z()) < 1e-12 || std::abs(q.z()) < 1e-12) {
    return std::numeric_limits<double>::infinity();
  }
  return 0.5 * ((p.hnormalized() - x2).squaredNorm() + (q.hnormalized() - x1).squaredNorm());
}

// Ransac estimator: minimal DLT in Hartley-normalised coordinates, residuals in the caller's.
struct HomographyModel {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d H_inv = Eigen::Matrix3d::Identity();
};

class HomographyRansacEstimator {
 public:
  using Model = HomographyModel;
  static constexpr int kMinSamples = 4;

  HomographyRansacEstimator(std::span<const Eigen::Vector2d> x1,
                            std::span<const Eigen::Vector2d> x2, int max_refine_iterations)
      : x1_(x1),
        x2_(x2),
        T1_(NormalisingTransform(x1)),
        T2_(NormalisingTransform(x2)),
        T2_inv_(T2_.inverse()),
        max_refine_iterations_(max_refine_iterations) {
    n1_.resize(x1.size());
    n2_.resize(x2.size());
    for (size_t i = 0; i < x1.size(); ++i) {
      n1_[i] = Apply(T1_, x1[i]);
      n2_[i] = Apply(T2_, x2[i]);
    }
  }

  int NumData() const { return static_cast<int>(x1_.size()); }

  void EstimateMinimal(std::span<const int> sample, std::vector<Model>* models) const {
    std::array<Eigen::Vector2d, 4> a, b;
    for (int k = 0; k < 4; ++k) {
      a[k] = n1_[sample[k]];
      b[k] = n2_[sample[k]];
    }
    Eigen::Matrix3d Hn;
    if (DegenerateSample(a) || DegenerateSample(b) || !MinimalDlt(a, b, &Hn)) return;
    const Eigen::Matrix3d H = T2_inv_ * Hn * T1_;
    if (!H.allFinite() || std::abs(H.determinant()) < 1e-300) return;
    models->push_back({H, H.inverse()});
  }

  double SquaredResidual(const Model& model, int i) const {
    return SquaredError(model.H, model.H_inv, x1_[i], x2_[i]);
  }

  bool Refine(std::span<const int> inliers, Model* model) const {
    std::vector<Eigen::Vector2d> in1, in2;
    in1.reserve(inliers.size());
    in2.reserve(inliers.size());
    for (const int i : inliers) {
      in1.push_back(x1_[i]);
      in2.push_back(x2_[i]);
    }
    Eigen::Matrix3d H = Normalise(model->H);
    Eigen::Matrix3d refit;
    if (HomographyDlt(in1, in2, &refit)) H = refit;
    if (max_refine_iterations_ > 0) RefineHomography(in1, in2, max_refine_iterations_, &H);
    if (!H.allFinite() || std::abs(H.determinant()) < 1e-300) return false;
    *model = {H, H.inverse()};
    return true;
  }

 private:
  std::span<const Eigen::Vector2d> x1_, x2_;
  Eigen::Matrix3d T1_, T2_, T2_inv_;
  int max_refine_iterations_ = 0;
  std::vector<Eigen::Vector2d> n1_, n2_;
};

}  // namespace

void HomographyEstimatorOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(inlier_threshold, 0.0);
  MAVIS_CHECK_OPTION_GT(confidence, 0.0);
  MAVIS_CHECK_OPTION_LT(confidence, 1.0);
  MAVIS_CHECK_OPTION_GE(min_iterations, 1);
  MAVIS_CHECK_OPTION_GE(max_iterations, min_iterations);
  MAVIS_CHECK_OPTION_GE(max_refine_iterations, 0);
}

bool HomographyDlt(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                   Eigen::Matrix3d* H) {
  MAVIS_CHECK(x1.size() == x2.size(), "{} vs {} points", x1.size(), x2.size());
  if (x1.size() < 4) return false;
  const Eigen::Matrix3d T1 = NormalisingTransform(x1);
  const Eigen::Matrix3d T2 = NormalisingTransform(x2);
  Eigen::MatrixXd A(2 * x1.size(), 9);
  for (size_t i = 0; i < x1.size(); ++i) {
    Eigen::Matrix<double, 2, 9> rows;
    DltRows(Apply(T1, x1[i]), Apply(T2, x2[i]), &rows);
    A.middleRows<2>(2 * static_cast<Eigen::Index>(i)) = rows;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  // A one-dimensional null space is needed: the second-smallest singular value must stand
  // clear of zero (collinear or repeated points give a larger null space).
  if (!(s(7) > 1e-9 * s(0))) return false;
  const Eigen::Matrix3d Hn = FromRowMajor(svd.matrixV().col(8));
  const Eigen::Matrix3d Hd = T2.inverse() * Hn * T1;
  if (!Hd.allFinite() || std::abs(Hd.determinant()) < 1e-300) return false;
  *H = Normalise(Hd);
  return true;
}

bool SymmetricTransferResiduals(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1,
                                const Eigen::Vector2d& x2, Eigen::Vector4d* residuals,
                                Eigen::Matrix<double, 4, 9>* J_r_h) {
  const double det = H.determinant();
  if (!std::isfinite(det) || std::abs(det) < 1e-300) return false;
  const Eigen::Matrix3d G = H.inverse();
  const Eigen::Vector3d x1h = x1.homogeneous();
  const Eigen::Vector3d p = H * x1h;
  const Eigen::Vector3d q = G * x2.homogeneous();
  if (std::abs(p.z()) < 1e-12 || std::abs(q.z()) < 1e-12) return false;
  residuals->head<2>() = p.hnormalized() - x2;
  residuals->tail<2>() = q.hnormalized() - x1;
  if (J_r_h != nullptr) {
    auto dpi = [](const Eigen::Vector3d& v) {
      Eigen::Matrix<double, 2, 3> J;
      const double iz = 1.0 / v.z();
      J << iz, 0.0, -v.x() * iz * iz, 0.0, iz, -v.y() * iz * iz;
      return J;
    };
    const Eigen::Matrix<double, 2, 3> Jp = dpi(p);
    // d(H^-1)/dH_ij = -G e_i e_j^T G, so dq/dH_ij = -G.col(i) q_j.
    const Eigen::Matrix<double, 2, 3> JqG = -dpi(q) * G;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        J_r_h->block<2, 1>(0, 3 * i + j) = Jp.col(i) * x1h(j);
        J_r_h->block<2, 1>(2, 3 * i + j) = JqG.col(i) * q(j);
      }
    }
  }
  return true;
}

double RefineHomography(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                        int max_iterations, Eigen::Matrix3d* H) {
  MAVIS_CHECK(x1.size() == x2.size(), "{} vs {} points", x1.size(), x2.size());
  if (x1.empty()) return 0.0;
  auto cost_of = [&](const Eigen::Matrix3d& M) {
    double cost = 0.0;
    Eigen::Vector4d r;
    for (size_t i = 0; i < x1.size(); ++i) {
      if (!SymmetricTransferResiduals(M, x1[i], x2[i], &r)) {
        return std::numeric_limits<double>::infinity();
      }
      cost += r.squaredNorm();
    }
    return cost;
  };
  Eigen::Matrix3d current = Normalise(*H);
  double cost = cost_of(current);
  double lambda = 1e-4;
  for (int iteration = 0; iteration < max_iterations && std::isfinite(cost); ++iteration) {
    Eigen::Matrix<double, 9, 9> JtJ = Eigen::Matrix<double, 9, 9>::Zero();
    Eigen::Matrix<double, 9, 1> Jtr = Eigen::Matrix<double, 9, 1>::Zero();
    Eigen::Vector4d r;
    Eigen::Matrix<double, 4, 9> J;
    for (size_t i = 0; i < x1.size(); ++i) {
      SymmetricTransferResiduals(current, x1[i], x2[i], &r, &J);
      JtJ.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
      Jtr.noalias() += J.transpose() * r;
    }
    JtJ = JtJ.selfadjointView<Eigen::Lower>();
    // The cost is invariant to the scale of H (J h = 0); the damping fixes that gauge.
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Eigen::Matrix<double, 9, 9> A = JtJ;
      A.diagonal() += lambda * (JtJ.diagonal().array() + 1e-12).matrix();
      const Eigen::Matrix<double, 9, 1> delta = A.ldlt().solve(-Jtr);
      if (!delta.allFinite()) break;
      const Eigen::Matrix3d candidate = Normalise(current + FromRowMajor(delta));
      const double candidate_cost = cost_of(candidate);
      if (candidate_cost < cost) {
        const double decrease = cost - candidate_cost;
        current = candidate;
        cost = candidate_cost;
        lambda = std::max(lambda / 4.0, 1e-12);
        improved = true;
        if (decrease <= 1e-12 * cost || delta.norm() < 1e-14) iteration = max_iterations;
      } else {
        lambda *= 8.0;
      }
    }
    if (!improved) break;
  }
  *H = current;
  return std::sqrt(cost / (2.0 * static_cast<double>(x1.size())));
}

double SymmetricTransferErrorSquared(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1,
                                     const Eigen::Vector2d& x2) {
  const double det = H.determinant();
  if (!std::isfinite(det) || std::abs(det) < 1e-300) return std::numeric_limits<double>::infinity();
  return SquaredError(H, H.inverse(), x1, x2);
}

HomographyEstimator::HomographyEstimator(const HomographyEstimatorOptions& options)
    : options_(options) {
  options_.Check();
}

HomographyResult HomographyEstimator::Estimate(std::span<const Eigen::Vector2d> x1,
                                               std::span<const Eigen::Vector2d> x2) const {
  MAVIS_CHECK(x1.size() == x2.size(), "{} vs {} points", x1.size(), x2.size());
  HomographyResult result;
  const int n = static_cast<int>(x1.size());
  if (n < 4) {
    result.message = fmt::format("{} correspondences, need 4", n);
    return result;
  }
  for (int i = 0; i < n; ++i) {
    if (!x1[i].allFinite() || !x2[i].allFinite()) {
      result.message = fmt::format("correspondence {} is not finite", i);
      return result;
    }
  }
  const HomographyRansacEstimator estimator(x1, x2, options_.max_refine_iterations);
  const RansacOptions ransac{.threshold = options_.inlier_threshold,
                             .confidence = options_.confidence,
                             .min_iterations = options_.min_iterations,
                             .max_iterations = options_.max_iterations,
                             .local_optimization = false,
                             .seed = options_.seed};
  RansacResult<HomographyModel> consensus = Ransac(estimator, ransac);
  result.num_iterations = consensus.num_iterations;
  if (!consensus.success) {
    result.message = std::move(consensus.message);
    return result;
  }
  result.success = true;
  result.H = Normalise(consensus.model.H);
  result.inlier_mask = std::move(consensus.inlier_mask);
  result.num_inliers = consensus.num_inliers;
  double sum_squared = 0.0;
  for (int i = 0; i < n; ++i) {
    if (result.inlier_mask[i]) {
      sum_squared += SquaredError(consensus.model.H, consensus.model.H_inv, x1[i], x2[i]);
    }
  }
  result.rms_error = std::sqrt(sum_squared / result.num_inliers);
  return result;
}

namespace {

// A candidate motion is kept when it is a rigid motion that reproduces Hs.
bool ConsistentMotion(const Eigen::Matrix3d& Hs, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                      const Eigen::Vector3d& n) {
  constexpr double kTolerance = 1e-6;
  if (!R.allFinite() || !t.allFinite() || !n.allFinite()) return false;
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > kTolerance) return false;
  if (R.determinant() < 0.0) return false;
  return (Hs - R - t * n.transpose()).norm() <= kTolerance * Hs.norm();
}

bool PlaneInFront(const Eigen::Matrix3d& Hs, const Eigen::Vector3d& n,
                  std::span<const Eigen::Vector2d> x1) {
  if (x1.empty()) return n.z() > 0.0;
  size_t in_front = 0;
  for (const Eigen::Vector2d& x : x1) {
    const Eigen::Vector3d ray = x.homogeneous();
    if (n.dot(ray) > 0.0 && (Hs * ray).z() > 0.0) ++in_front;
  }
  return 10 * in_front >= 9 * x1.size();
}

}  // namespace

std::vector<HomographyMotion> DecomposeHomography(const Eigen::Matrix3d& H,
                                                  std::span<const Eigen::Vector2d> x1) {
  std::vector<HomographyMotion> motions;
  if (!H.allFinite()) return motions;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd_h(H);
  const Eigen::Vector3d sv = svd_h.singularValues();
  if (!(sv(2) > 1e-12 * sv(0))) return motions;
  auto add = [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Eigen::Vector3d& n) {
    const SE3d T(SO3d::FromMatrix(R), t);
    for (const HomographyMotion& m : motions) {
      if ((m.T_2_1.rotation().matrix() - R).norm() < 1e-9 &&
          (m.T_2_1.translation() - t).norm() < 1e-9 && (m.normal_1 - n).norm() < 1e-9) {
        return;
      }
    }
    motions.push_back({T, n});
  };
  for (const double sign : {1.0, -1.0}) {
    // The middle singular value of R + t n^T is 1 (n is orthogonal to n x R^T t).
    const Eigen::Matrix3d Hs = sign * H / sv(1);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Hs, Eigen::ComputeFullV);
    const Eigen::Vector3d s = svd.singularValues();
    const Eigen::Matrix3d V = svd.matrixV();
    const double s1 = s(0) * s(0), s3 = s(2) * s(2);
    if (s1 - s3 < 1e-12) {
      // Pure rotation: any plane fits, the translation is zero.
      const Eigen::Matrix3d R = SO3d::FromMatrix(Hs).matrix();
      if (ConsistentMotion(Hs, R, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ())) {
        add(R, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
      }
      continue;
    }
    const Eigen::Vector3d v1 = V.col(0), v2 = V.col(1), v3 = V.col(2);
    const double a = std::sqrt(std::max(0.0, 1.0 - s3));
    const double b = std::sqrt(std::max(0.0, s1 - 1.0));
    const double c = std::sqrt(s1 - s3);
    for (const Eigen::Vector3d& u :
         {Eigen::Vector3d((a * v1 + b * v3) / c), Eigen::Vector3d((a * v1 - b * v3) / c)}) {
      Eigen::Matrix3d U, W;
      U << v2, u, v2.cross(u);
      W << Hs * v2, Hs * u, (Hs * v2).cross(Hs * u);
      const Eigen::Matrix3d R = W * U.transpose();
      const Eigen::Vector3d n = v2.cross(u).normalized();
      const Eigen::Vector3d t = (Hs - R) * n;
      for (const double flip : {1.0, -1.0}) {
        if (ConsistentMotion(Hs, R, flip * t, flip * n) && PlaneInFront(Hs, flip * n, x1)) {
          add(R, flip * t, flip * n);
        }
      }
    }
  }
  return motions;
}

}  // namespace mavis
