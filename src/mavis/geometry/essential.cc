#include "mavis/geometry/essential.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "mavis/base/errors.h"
#include "mavis/geometry/internal/two_view_points.h"

namespace mavis {
namespace {

// Polynomials of degree <= 3 in (x, y, z), one coefficient per monomial in this order: the ten
// cubics first (grevlex, x > y > z), then the ten monomials of degree <= 2, which are the
// standard monomials (the basis of the quotient ring) of the five-point system.
constexpr int kNumMonomials = 20;
using Poly = std::array<double, kNumMonomials>;
struct Exponent {
  int x, y, z;
};
constexpr std::array<Exponent, kNumMonomials> kExponents = {{
    {3, 0, 0}, {2, 1, 0}, {1, 2, 0}, {0, 3, 0}, {2, 0, 1}, {1, 1, 1}, {0, 2, 1},
    {1, 0, 2}, {0, 1, 2}, {0, 0, 3}, {2, 0, 0}, {1, 1, 0}, {0, 2, 0}, {1, 0, 1},
    {0, 1, 1}, {0, 0, 2}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0},
}};
constexpr int kFirstQuadratic = 10;

constexpr int MonomialIndex(int ex, int ey, int ez) {
  for (int i = 0; i < kNumMonomials; ++i) {
    if (kExponents[i].x == ex && kExponents[i].y == ey && kExponents[i].z == ez) return i;
  }
  return -1;
}

// Index of monomial i times x, y, z (only for i of degree <= 2).
struct ShiftTable {
  std::array<std::array<int, 3>, kNumMonomials> by{};
  constexpr ShiftTable() {
    for (int i = 0; i < kNumMonomials; ++i) {
      const Exponent e = kExponents[i];
      by[i] = {MonomialIndex(e.x + 1, e.y, e.z), MonomialIndex(e.x, e.y + 1, e.z),
               MonomialIndex(e.x, e.y, e.z + 1)};
    }
  }
};
constexpr ShiftTable kShift;
constexpr int kIndexX = MonomialIndex(1, 0, 0), kIndexY = MonomialIndex(0, 1, 0),
              kIndexZ = MonomialIndex(0, 0, 1), kIndexOne = MonomialIndex(0, 0, 0);

Poly Linear(double cx, double cy, double cz, double c1) {
  Poly p{};
  p[kIndexX] = cx;
  p[kIndexY] = cy;
  p[kIndexZ] = cz;
  p[kIndexOne] = c1;
  return p;
}

// p (degree <= 2) times the linear polynomial l.
Poly MulLinear(const Poly& p, const Poly& l) {
  Poly out{};
  const double lx = l[kIndexX], ly = l[kIndexY], lz = l[kIndexZ], l1 = l[kIndexOne];
  for (int i = kFirstQuadratic; i < kNumMonomials; ++i) {
    const double c = p[i];
    if (c == 0.0) continue;
    out[kShift.by[i][0]] += c * lx;
    out[kShift.by[i][1]] += c * ly;
    out[kShift.by[i][2]] += c * lz;
    out[i] += c * l1;
  }
  return out;
}

Poly operator+(Poly a, const Poly& b) {
  for (int i = 0; i < kNumMonomials; ++i) a[i] += b[i];
  return a;
}
Poly operator-(Poly a, const Poly& b) {
  for (int i = 0; i < kNumMonomials; ++i) a[i] -= b[i];
  return a;
}
Poly operator*(double s, Poly a) {
  for (double& c : a) c *= s;
  return a;
}

Eigen::Matrix3d Reshape(const Eigen::Matrix<double, 9, 1>& e) {
  Eigen::Matrix3d E;
  E << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  return E;
}

// Projects onto the essential manifold: singular values (1, 1, 0), unit Frobenius norm / sqrt 2.
Eigen::Matrix3d ProjectToEssential(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal() * svd.matrixV().transpose();
}

// Linear eight-point fit (least squares over all given correspondences), then the projection.
bool EssentialEightPoint(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                         std::span<const int> indices, Eigen::Matrix3d* E) {
  if (indices.size() < 8) return false;
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  for (const int i : indices) {
    const Eigen::Vector3d a = x1[i].homogeneous(), b = x2[i].homogeneous();
    Eigen::Matrix<double, 9, 1> row;
    row << b(0) * a, b(1) * a, b(2) * a;
    AtA.selfadjointView<Eigen::Lower>().rankUpdate(row);
  }
  AtA = AtA.selfadjointView<Eigen::Lower>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(AtA);
  if (eig.info() != Eigen::Success) return false;
  // A one-dimensional null space is needed (rank 8 data).
  if (!(eig.eigenvalues()(1) > 1e-12 * eig.eigenvalues()(8))) return false;
  *E = ProjectToEssential(Reshape(eig.eigenvectors().col(0)));
  return E->allFinite();
}

double SampsonResidual(const Eigen::Matrix3d& E, const Eigen::Vector2d& x1,
                       const Eigen::Vector2d& x2) {
  const Eigen::Vector3d a = x1.homogeneous(), b = x2.homogeneous();
  const Eigen::Vector3d Ea = E * a, Etb = E.transpose() * b;
  const double den = Ea.head<2>().squaredNorm() + Etb.head<2>().squaredNorm();
  if (!(den > 0.0)) return std::numeric_limits<double>::infinity();
  return b.dot(Ea) / std::sqrt(den);
}

// Levenberg-Marquardt on the summed squared Sampson residuals, E = U diag(1, 1, 0) V^T with
// U <- U Exp(a), V <- V Exp(b). The joint rotation about the third axes is a gauge the damping
// fixes.
void RefineEssentialSampson(std::span<const Eigen::Vector2d> x1,
                            std::span<const Eigen::Vector2d> x2, std::span<const int> indices,
                            int max_iterations, Eigen::Matrix3d* E) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(*E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0.0) U = -U;
  if (V.determinant() < 0.0) V = -V;
  const Eigen::Matrix3d D = Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal();
  const int m = static_cast<int>(indices.size());
  auto residuals = [&](const Eigen::Matrix3d& Ua, const Eigen::Matrix3d& Va, Eigen::VectorXd* r) {
    const Eigen::Matrix3d M = Ua * D * Va.transpose();
    r->resize(m);
    for (int k = 0; k < m; ++k) (*r)(k) = SampsonResidual(M, x1[indices[k]], x2[indices[k]]);
  };
  auto perturbed = [&](const Eigen::Matrix<double, 6, 1>& d, Eigen::Matrix3d* Ua,
                       Eigen::Matrix3d* Va) {
    *Ua = U * SO3d::Exp(d.head<3>()).matrix();
    *Va = V * SO3d::Exp(d.tail<3>()).matrix();
  };
  Eigen::VectorXd r;
  residuals(U, V, &r);
  double cost = r.squaredNorm();
  if (!std::isfinite(cost)) return;
  double lambda = 1e-3;
  constexpr double kStep = 1e-6;
  Eigen::MatrixXd J(m, 6);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    for (int j = 0; j < 6; ++j) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      Eigen::Matrix3d Ua, Va;
      Eigen::VectorXd rp, rm;
      d(j) = kStep;
      perturbed(d, &Ua, &Va);
      residuals(Ua, Va, &rp);
      d(j) = -kStep;
      perturbed(d, &Ua, &Va);
      residuals(Ua, Va, &rm);
      J.col(j) = (rp - rm) / (2.0 * kStep);
    }
    const Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> Jtr = J.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 6 && !improved; ++attempt) {
      Eigen::Matrix<double, 6, 6> A = JtJ;
      A.diagonal() += lambda * (JtJ.diagonal().array() + 1e-12).matrix();
      const Eigen::Matrix<double, 6, 1> delta = A.ldlt().solve(-Jtr);
      if (!delta.allFinite()) return;
      Eigen::Matrix3d Ua, Va;
      perturbed(delta, &Ua, &Va);
      Eigen::VectorXd rn;
      residuals(Ua, Va, &rn);
      const double new_cost = rn.squaredNorm();
      if (new_cost < cost) {
        const bool converged = cost - new_cost <= 1e-10 * cost;
        U = Ua;
        V = Va;
        r = rn;
        cost = new_cost;
        lambda = std::max(lambda * 0.25, 1e-12);
        improved = true;
        if (converged) iteration = max_iterations;
      } else {
        lambda *= 8.0;
      }
    }
    if (!improved) break;
  }
  *E = U * D * V.transpose();
}

class EssentialRansacEstimator {
 public:
  using Model = Eigen::Matrix3d;
  static constexpr int kMinSamples = 5;

  EssentialRansacEstimator(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2)
      : x1_(x1), x2_(x2) {}

  int NumData() const { return static_cast<int>(x1_.size()); }

  void EstimateMinimal(std::span<const int> sample, std::vector<Model>* models) const {
    std::array<Eigen::Vector2d, 5> a, b;
    for (int k = 0; k < 5; ++k) {
      a[k] = x1_[sample[k]];
      b[k] = x2_[sample[k]];
    }
    *models = EssentialFivePoint(a, b);
  }

  double SquaredResidual(const Model& E, int i) const {
    return SampsonDistanceSquared(E, x1_[i], x2_[i]);
  }

  bool Refine(std::span<const int> inliers, Model* E) const {
    auto cost = [&](const Eigen::Matrix3d& M) {
      double c = 0.0;
      for (const int i : inliers) c += SampsonDistanceSquared(M, x1_[i], x2_[i]);
      return c;
    };
    Eigen::Matrix3d start = ProjectToEssential(*E);
    Eigen::Matrix3d linear;
    if (EssentialEightPoint(x1_, x2_, inliers, &linear) && cost(linear) < cost(start)) {
      start = linear;
    }
    RefineEssentialSampson(x1_, x2_, inliers, /*max_iterations=*/10, &start);
    if (!start.allFinite()) return false;
    *E = start;
    return true;
  }

 private:
  std::span<const Eigen::Vector2d> x1_, x2_;
};

}  // namespace

std::vector<Eigen::Matrix3d> EssentialFivePoint(std::span<const Eigen::Vector2d> x1,
                                                std::span<const Eigen::Vector2d> x2) {
  MAVIS_CHECK(x1.size() == 5 && x2.size() == 5, "five-point needs 5 + 5 points, got {} + {}",
              x1.size(), x2.size());
  std::vector<Eigen::Matrix3d> solutions;
  // Epipolar constraints x2^T E x1 = 0 on the row-major entries of E.
  Eigen::Matrix<double, 9, 5> Qt;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d a = x1[i].homogeneous(), b = x2[i].homogeneous();
    Qt.col(i) << b(0) * a, b(1) * a, b(2) * a;
  }
  if (!Qt.allFinite()) return solutions;
  // The last four columns of Q's full Householder factor span the null space of the rows.
  const Eigen::HouseholderQR<Eigen::Matrix<double, 9, 5>> qr(Qt);
  const Eigen::Matrix<double, 9, 9> basis = qr.householderQ();
  if (!(std::abs(qr.matrixQR()(4, 4)) > 1e-12 * std::abs(qr.matrixQR()(0, 0)))) {
    return solutions;  // the five constraints are dependent
  }
  // E = x X + y Y + z Z + W.
  const Eigen::Matrix3d X = Reshape(basis.col(5)), Y = Reshape(basis.col(6)),
                        Z = Reshape(basis.col(7)), W = Reshape(basis.col(8));
  std::array<std::array<Poly, 3>, 3> e;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) e[r][c] = Linear(X(r, c), Y(r, c), Z(r, c), W(r, c));
  }
  // Ten cubic constraints: det(E) = 0 and 2 E E^T E - tr(E E^T) E = 0.
  Eigen::Matrix<double, 10, kNumMonomials> A;
  const Poly det = MulLinear(MulLinear(e[1][1], e[2][2]) - MulLinear(e[1][2], e[2][1]), e[0][0]) -
                   MulLinear(MulLinear(e[1][0], e[2][2]) - MulLinear(e[1][2], e[2][0]), e[0][1]) +
                   MulLinear(MulLinear(e[1][0], e[2][1]) - MulLinear(e[1][1], e[2][0]), e[0][2]);
  std::array<std::array<Poly, 3>, 3> eet{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) eet[r][c] = eet[r][c] + MulLinear(e[r][k], e[c][k]);
    }
  }
  const Poly trace = eet[0][0] + eet[1][1] + eet[2][2];
  for (int j = 0; j < kNumMonomials; ++j) A(0, j) = det[j];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      Poly p = -1.0 * MulLinear(trace, e[r][c]);
      for (int k = 0; k < 3; ++k) p = p + 2.0 * MulLinear(eet[r][k], e[k][c]);
      for (int j = 0; j < kNumMonomials; ++j) A(1 + 3 * r + c, j) = p[j];
    }
  }
  // Gauss-Jordan: cubic monomial i = -B.row(i) * (standard monomials).
  const Eigen::FullPivLU<Eigen::Matrix<double, 10, 10>> lu(A.leftCols<10>());
  if (!lu.isInvertible()) return solutions;
  const Eigen::Matrix<double, 10, 10> B = lu.solve(A.rightCols<10>());
  if (!B.allFinite()) return solutions;
  // Action matrix of multiplication by z on the basis b = [x^2 xy y^2 xz yz z^2 x y z 1]:
  // M b = z b, so at every solution b is an eigenvector with eigenvalue z.
  Eigen::Matrix<double, 10, 10> M = Eigen::Matrix<double, 10, 10>::Zero();
  M.row(0) = -B.row(MonomialIndex(2, 0, 1));
  M.row(1) = -B.row(MonomialIndex(1, 1, 1));
  M.row(2) = -B.row(MonomialIndex(0, 2, 1));
  M.row(3) = -B.row(MonomialIndex(1, 0, 2));
  M.row(4) = -B.row(MonomialIndex(0, 1, 2));
  M.row(5) = -B.row(MonomialIndex(0, 0, 3));
  M(6, MonomialIndex(1, 0, 1) - kFirstQuadratic) = 1.0;
  M(7, MonomialIndex(0, 1, 1) - kFirstQuadratic) = 1.0;
  M(8, MonomialIndex(0, 0, 2) - kFirstQuadratic) = 1.0;
  M(9, kIndexZ - kFirstQuadratic) = 1.0;
  const Eigen::EigenSolver<Eigen::Matrix<double, 10, 10>> eig(M);
  if (eig.info() != Eigen::Success) return solutions;
  for (int k = 0; k < 10; ++k) {
    const std::complex<double> lambda = eig.eigenvalues()(k);
    if (std::abs(lambda.imag()) > 1e-8 * (1.0 + std::abs(lambda.real()))) continue;
    const Eigen::Matrix<double, 10, 1> v = eig.eigenvectors().col(k).real();
    const double w = v(kIndexOne - kFirstQuadratic);
    if (std::abs(w) < 1e-12 * v.norm()) continue;  // a solution at infinity
    const double x = v(kIndexX - kFirstQuadratic) / w;
    const double y = v(kIndexY - kFirstQuadratic) / w;
    const double z = lambda.real();
    Eigen::Matrix3d E = x * X + y * Y + z * Z + W;
    const double norm = E.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) continue;
    E /= norm;
    solutions.push_back(E);
  }
  return solutions;
}

double SampsonDistanceSquared(const Eigen::Matrix3d& E, const Eigen::Vector2d& x1,
                              const Eigen::Vector2d& x2) {
  const double r = SampsonResidual(E, x1, x2);
  return r * r;
}

void EssentialOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GT(focal_px, 0.0);
  ransac.Check();
}

EssentialResult EstimateEssential(std::span<const Eigen::Vector2d> x1,
                                  std::span<const Eigen::Vector2d> x2,
                                  const EssentialOptions& options) {
  options.Check();
  MAVIS_CHECK(x1.size() == x2.size(), "{} vs {} points", x1.size(), x2.size());
  EssentialResult result;
  const int n = static_cast<int>(x1.size());
  result.inlier_mask.assign(x1.size(), 0);
  if (n < 5) {
    result.message = fmt::format("{} correspondences, need 5", n);
    return result;
  }
  for (int i = 0; i < n; ++i) {
    if (!x1[i].allFinite() || !x2[i].allFinite()) {
      result.message = fmt::format("correspondence {} is not finite", i);
      return result;
    }
  }
  RansacOptions ransac = options.ransac;
  ransac.threshold = options.max_error_px / options.focal_px;
  result = Ransac(EssentialRansacEstimator(x1, x2), ransac);
  if (result.success) result.model = ProjectToEssential(result.model) / std::sqrt(2.0);
  return result;
}

RelativePose RecoverRelativePose(const Eigen::Matrix3d& E, std::span<const Eigen::Vector2d> x1,
                                 std::span<const Eigen::Vector2d> x2, std::span<const char> mask) {
  MAVIS_CHECK(x1.size() == x2.size(), "{} vs {} points", x1.size(), x2.size());
  MAVIS_CHECK(mask.empty() || mask.size() == x1.size(), "mask of {} for {} points", mask.size(),
              x1.size());
  RelativePose best;
  best.in_front_mask.assign(x1.size(), 0);
  if (!E.allFinite()) return best;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0.0) U = -U;
  if (V.determinant() < 0.0) V = -V;
  Eigen::Matrix3d Wm;
  Wm << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  const std::array<Eigen::Matrix3d, 2> rotations = {U * Wm * V.transpose(),
                                                    U * Wm.transpose() * V.transpose()};
  const Eigen::Vector3d t = U.col(2).normalized();
  std::vector<char> in_front(x1.size());
  for (const Eigen::Matrix3d& R : rotations) {
    for (const double sign : {1.0, -1.0}) {
      const Eigen::Vector3d ts = sign * t;
      int count = 0;
      for (size_t i = 0; i < x1.size(); ++i) {
        in_front[i] = 0;
        if (!mask.empty() && !mask[i]) continue;
        internal::TwoViewPoint p;
        if (internal::TriangulateMidpoint(R, ts, x1[i], x2[i], &p) && p.depth_1 > 0.0 &&
            p.depth_2 > 0.0) {
          in_front[i] = 1;
          ++count;
        }
      }
      if (count > best.num_in_front) {
        best.num_in_front = count;
        best.T_2_1 = SE3d(SO3d::FromMatrix(R), ts);
        best.in_front_mask = in_front;
      }
    }
  }
  best.success = best.num_in_front > 0;
  return best;
}

}  // namespace mavis
