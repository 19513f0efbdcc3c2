#include "mavis/sim/min_snap.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include "mavis/base/errors.h"

namespace mavis::sim {

namespace {

constexpr int kDegree = 7;
constexpr int kNumCoeffs = kDegree + 1;
constexpr int kContinuousOrders = 6;  // derivatives continuous at interior waypoints
constexpr int kBoundaryOrders = 3;    // derivatives fixed to zero at both ends

// d^n/dtau^n of tau^k at tau: k!/(k-n)! tau^(k-n).
double MonomialDerivative(int k, int n, double tau) {
  if (n > k) return 0.0;
  double factor = 1.0;
  for (int i = 0; i < n; ++i) factor *= static_cast<double>(k - i);
  return factor * std::pow(tau, k - n);
}

}  // namespace

PiecewisePolynomial::PiecewisePolynomial(std::vector<Eigen::MatrixXd> coefficients,
                                         std::vector<double> durations_s)
    : coefficients_(std::move(coefficients)), durations_s_(std::move(durations_s)) {
  MAVIS_CHECK(coefficients_.size() == durations_s_.size() && !durations_s_.empty(),
              "{} coefficient blocks for {} segments", coefficients_.size(), durations_s_.size());
  knots_s_.reserve(durations_s_.size() + 1);
  knots_s_.push_back(0.0);
  for (const double d : durations_s_) {
    MAVIS_CHECK(d > 0.0, "segment duration {} s", d);
    knots_s_.push_back(knots_s_.back() + d);
  }
}

int PiecewisePolynomial::num_dims() const {
  return coefficients_.empty() ? 0 : static_cast<int>(coefficients_.front().rows());
}

Eigen::VectorXd PiecewisePolynomial::Evaluate(double t_s, int order) const {
  MAVIS_CHECK(!coefficients_.empty(), "empty polynomial");
  MAVIS_CHECK(order >= 0, "derivative order {}", order);
  const double t = std::clamp(t_s, 0.0, duration_s());
  // The segment whose [start, end) holds t; the last one also holds the end point.
  const auto it = std::upper_bound(knots_s_.begin(), knots_s_.end(), t);
  const int i = std::clamp(static_cast<int>(it - knots_s_.begin()) - 1, 0, num_segments() - 1);
  const double T = durations_s_[i];
  const double tau = (t - knots_s_[i]) / T;
  const Eigen::MatrixXd& c = coefficients_[i];
  Eigen::VectorXd value = Eigen::VectorXd::Zero(c.rows());
  for (int k = order; k < c.cols(); ++k) value += c.col(k) * MonomialDerivative(k, order, tau);
  return value / std::pow(T, order);
}

PiecewisePolynomial SolveMinSnap(const Eigen::MatrixXd& waypoints,
                                 const std::vector<double>& durations_s) {
  const int num_segments = static_cast<int>(waypoints.cols()) - 1;
  MAVIS_CHECK(num_segments >= 1, "min-snap needs 2 waypoints, got {}", waypoints.cols());
  MAVIS_CHECK(static_cast<int>(durations_s.size()) == num_segments, "{} durations for {} segments",
              durations_s.size(), num_segments);
  for (const double d : durations_s) MAVIS_CHECK(d > 0.0, "segment duration {} s", d);

  // One square linear system, shared by every dimension: unknowns are the 8 coefficients of
  // each segment in normalised time. Rows: positions at both ends of every segment, rest at the
  // two ends, continuity of derivatives 1..6 at interior waypoints (scaled by T_i^n so that all
  // rows are O(1) whatever the durations).
  const int n = kNumCoeffs * num_segments;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, waypoints.rows());
  int row = 0;
  auto add_derivative = [&](int r, int segment, int order, double tau, double scale) {
    for (int k = order; k < kNumCoeffs; ++k) {
      triplets.emplace_back(r, kNumCoeffs * segment + k, scale * MonomialDerivative(k, order, tau));
    }
  };
  for (int i = 0; i < num_segments; ++i) {
    add_derivative(row, i, 0, 0.0, 1.0);
    rhs.row(row++) = waypoints.col(i).transpose();
    add_derivative(row, i, 0, 1.0, 1.0);
    rhs.row(row++) = waypoints.col(i + 1).transpose();
  }
  for (int order = 1; order <= kBoundaryOrders; ++order) {
    add_derivative(row++, 0, order, 0.0, 1.0);
    add_derivative(row++, num_segments - 1, order, 1.0, 1.0);
  }
  for (int i = 0; i + 1 < num_segments; ++i) {
    const double ratio = durations_s[i] / durations_s[i + 1];
    for (int order = 1; order <= kContinuousOrders; ++order) {
      add_derivative(row, i, order, 1.0, 1.0);
      add_derivative(row, i + 1, order, 0.0, -std::pow(ratio, order));
      ++row;
    }
  }
  MAVIS_CHECK(row == n, "min-snap system has {} rows for {} unknowns", row, n);

  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> solver;
  solver.compute(A);
  MAVIS_CHECK(solver.info() == Eigen::Success, "min-snap system is singular");
  const Eigen::MatrixXd x = solver.solve(rhs);

  std::vector<Eigen::MatrixXd> coefficients(num_segments);
  for (int i = 0; i < num_segments; ++i) {
    coefficients[i] = x.middleRows(kNumCoeffs * i, kNumCoeffs).transpose();
  }
  return PiecewisePolynomial(std::move(coefficients), durations_s);
}

std::vector<double> AllocateSegmentDurations(const Eigen::MatrixXd& waypoints, double speed_mps,
                                             double min_duration_s) {
  MAVIS_CHECK(speed_mps > 0.0 && min_duration_s > 0.0, "speed {} m/s, min duration {} s", speed_mps,
              min_duration_s);
  MAVIS_CHECK(waypoints.cols() >= 2, "{} waypoints", waypoints.cols());
  const int num_segments = static_cast<int>(waypoints.cols()) - 1;
  const int pos_dims = std::min<int>(3, static_cast<int>(waypoints.rows()));
  std::vector<double> durations(num_segments);
  for (int i = 0; i < num_segments; ++i) {
    const double distance =
        (waypoints.col(i + 1).head(pos_dims) - waypoints.col(i).head(pos_dims)).norm();
    durations[i] = std::max(min_duration_s, distance / speed_mps);
  }
  durations.front() *= 2.0;
  if (num_segments > 1) durations.back() *= 2.0;
  return durations;
}

}  // namespace mavis::sim
