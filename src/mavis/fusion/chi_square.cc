#include "mavis/fusion/chi_square.h"

#include <cmath>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::fusion {

double ChiSquareCdf(int dof, double x) {
  MAVIS_CHECK(dof >= 1 && dof <= 3, "chi-square dof {} not in [1, 3]", dof);
  if (!(x > 0.0)) return 0.0;
  if (std::isinf(x)) return 1.0;
  switch (dof) {
    case 1:
      return std::erf(std::sqrt(0.5 * x));
    case 2:
      return -std::expm1(-0.5 * x);
    default:
      return std::erf(std::sqrt(0.5 * x)) -
             std::sqrt(2.0 * x / std::numbers::pi) * std::exp(-0.5 * x);
  }
}

double ChiSquareQuantile(int dof, double probability) {
  if (dof < 1 || dof > 3) {
    throw InvalidOptions(fmt::format("chi-square gate: dof = {}, must be 1, 2 or 3", dof));
  }
  if (!(probability > 0.0 && probability < 1.0)) {
    throw InvalidOptions(
        fmt::format("chi-square gate: probability = {}, must be in (0, 1)", probability));
  }
  if (dof == 2) return -2.0 * std::log1p(-probability);
  double lo = 0.0;
  double hi = 1.0;
  while (ChiSquareCdf(dof, hi) < probability) hi *= 2.0;
  // The CDF is monotone, so bisection converges; 200 halvings reach double precision.
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareCdf(dof, mid) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace mavis::fusion
