#include "mavis/fusion/consistency.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "mavis/base/errors.h"

namespace mavis::fusion {

namespace {

// Regularised lower incomplete gamma P(a, x): series below a + 1, Lentz continued fraction above
// (Numerical Recipes 6.2); both converge to double precision in well under 500 terms for the
// dof used here (up to a few thousand).
double RegularisedGammaP(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 10000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(log_prefactor);
  }
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefactor) * h;
}

}  // namespace

double ChiSquareCdfAnyDof(int dof, double x) {
  MAVIS_CHECK(dof >= 1, "chi-square dof {} < 1", dof);
  if (!(x > 0.0)) return 0.0;
  if (std::isinf(x)) return 1.0;
  return RegularisedGammaP(0.5 * dof, 0.5 * x);
}

double ChiSquareQuantileAnyDof(int dof, double probability) {
  if (dof < 1) throw InvalidOptions(fmt::format("chi-square: dof = {}, must be >= 1", dof));
  if (!(probability > 0.0 && probability < 1.0)) {
    throw InvalidOptions(
        fmt::format("chi-square: probability = {}, must be in (0, 1)", probability));
  }
  double lo = 0.0;
  double hi = std::max(1.0, 2.0 * dof);
  while (ChiSquareCdfAnyDof(dof, hi) < probability) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareCdfAnyDof(dof, mid) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double NormalisedErrorSquared(const Eigen::VectorXd& error, const Eigen::MatrixXd& covariance) {
  MAVIS_CHECK(covariance.rows() == error.size() && covariance.cols() == error.size(),
              "error of size {} with a {}x{} covariance", error.size(), covariance.rows(),
              covariance.cols());
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(covariance);
  MAVIS_CHECK(ldlt.info() == Eigen::Success && ldlt.isPositive(),
              "covariance is not positive definite");
  return error.dot(ldlt.solve(error));
}

ChiSquareInterval AverageChiSquareBounds(int dof, int num_runs, double probability) {
  MAVIS_CHECK(num_runs >= 1, "num_runs {} < 1", num_runs);
  const int total = dof * num_runs;
  return {ChiSquareQuantileAnyDof(total, 0.5 * (1.0 - probability)) / num_runs,
          ChiSquareQuantileAnyDof(total, 0.5 * (1.0 + probability)) / num_runs};
}

}  // namespace mavis::fusion
