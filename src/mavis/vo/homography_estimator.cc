#include "mavis/vo/homography_estimator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"

namespace mavis::vo {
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

int CountInliers(const Eigen::Matrix3d& H, std::span<const Eigen::Vector2d> x1,
                 std::span<const Eigen::Vector2d> x2, double threshold2, std::vector<char>* mask,
                 double* sum_squared) {
  const Eigen::Matrix3d H_inv = H.inverse();
  mask->assign(x1.size(), 0);
  int count = 0;
  *sum_squared = 0.0;
  for (size_t i = 0; i < x1.size(); ++i) {
    const double e2 = SquaredError(H, H_inv, x1[i], x2[i]);
    if (e2 <= threshold2) {
      (*mask)[i] = 1;
      ++count;
      *sum_squared += e2;
    }
  }
  return count;
}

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
  const Eigen::Matrix3d T1 = NormalisingTransform(x1);
  const Eigen::Matrix3d T2 = NormalisingTransform(x2);
  const Eigen::Matrix3d T2_inv = T2.inverse();
  std::vector<Eigen::Vector2d> n1(n), n2(n);
  for (int i = 0; i < n; ++i) {
    n1[i] = Apply(T1, x1[i]);
    n2[i] = Apply(T2, x2[i]);
  }

  const double threshold2 = options_.inlier_threshold * options_.inlier_threshold;
  Rng rng(options_.seed);
  Eigen::Matrix3d best_H = Eigen::Matrix3d::Identity();
  double best_cost = std::numeric_limits<double>::infinity();
  int best_inliers = 0;
  int needed = options_.max_iterations;
  int iteration = 0;
  for (; iteration < std::max(options_.min_iterations, std::min(needed, options_.max_iterations));
       ++iteration) {
    std::array<int, 4> idx{};
    for (int k = 0; k < 4; ++k) {
      bool fresh = false;
      while (!fresh) {
        idx[k] = static_cast<int>(rng.UniformInt(0, n - 1));
        fresh = std::find(idx.begin(), idx.begin() + k, idx[k]) == idx.begin() + k;
      }
    }
    std::array<Eigen::Vector2d, 4> a, b;
    for (int k = 0; k < 4; ++k) {
      a[k] = n1[idx[k]];
      b[k] = n2[idx[k]];
    }
    Eigen::Matrix3d Hn;
    if (DegenerateSample(a) || DegenerateSample(b) || !MinimalDlt(a, b, &Hn)) continue;
    const Eigen::Matrix3d H = T2_inv * Hn * T1;
    if (!H.allFinite() || std::abs(H.determinant()) < 1e-300) continue;
    const Eigen::Matrix3d H_inv = H.inverse();
    // MSAC: inliers cost their squared error, outliers the squared threshold.
    double cost = 0.0;
    int inliers = 0;
    for (int i = 0; i < n && cost < best_cost; ++i) {
      const double e2 = SquaredError(H, H_inv, x1[i], x2[i]);
      if (e2 <= threshold2) {
        cost += e2;
        ++inliers;
      } else {
        cost += threshold2;
      }
    }
    if (cost >= best_cost) continue;
    best_cost = cost;
    best_H = H;
    best_inliers = inliers;
    const double w = static_cast<double>(inliers) / n;
    const double p_fail = 1.0 - w * w * w * w;
    if (p_fail <= 1e-12) {
      needed = 0;
    } else {
      needed = static_cast<int>(std::ceil(std::log(1.0 - options_.confidence) / std::log(p_fail)));
    }
  }
  result.num_iterations = iteration;
  if (best_inliers < 4) {
    result.message = fmt::format("no consensus: best sample has {} inliers of {}", best_inliers, n);
    return result;
  }

  // Refit on the consensus, refine, take the refined model's inliers, once more if they moved.
  Eigen::Matrix3d H = Normalise(best_H);
  std::vector<char> mask;
  double sum_squared = 0.0;
  int count = CountInliers(H, x1, x2, threshold2, &mask, &sum_squared);
  for (int round = 0; round < 2; ++round) {
    std::vector<Eigen::Vector2d> in1, in2;
    in1.reserve(count);
    in2.reserve(count);
    for (int i = 0; i < n; ++i) {
      if (mask[i]) {
        in1.push_back(x1[i]);
        in2.push_back(x2[i]);
      }
    }
    Eigen::Matrix3d refit;
    if (in1.size() >= 4 && HomographyDlt(in1, in2, &refit)) H = refit;
    if (options_.max_refine_iterations > 0 && in1.size() >= 4) {
      RefineHomography(in1, in2, options_.max_refine_iterations, &H);
    }
    std::vector<char> new_mask;
    const int new_count = CountInliers(H, x1, x2, threshold2, &new_mask, &sum_squared);
    const bool same = new_mask == mask;
    mask = std::move(new_mask);
    count = new_count;
    if (same) break;
  }
  if (count < 4) {
    result.message = fmt::format("refined model keeps {} inliers of {}", count, n);
    return result;
  }
  result.success = true;
  result.H = H;
  result.inlier_mask = std::move(mask);
  result.num_inliers = count;
  result.rms_error = std::sqrt(sum_squared / count);
  return result;
}

}  // namespace mavis::vo
