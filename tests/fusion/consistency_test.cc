#include "mavis/fusion/consistency.h"

#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/fusion/chi_square.h"

namespace mavis::fusion {
namespace {

TEST(Consistency, ChiSquareAgreesWithTheClosedFormsAndTables) {
  for (int dof = 1; dof <= 3; ++dof) {
    for (const double p : {0.05, 0.5, 0.95, 0.999}) {
      EXPECT_NEAR(ChiSquareQuantileAnyDof(dof, p), ChiSquareQuantile(dof, p), 1e-8);
    }
  }
  // Tables: chi2(6) 0.999 = 22.458, chi2(10) 0.95 = 18.307, chi2(150) 0.025 = 117.985.
  EXPECT_NEAR(ChiSquareQuantileAnyDof(6, 0.999), 22.458, 1e-3);
  EXPECT_NEAR(ChiSquareQuantileAnyDof(10, 0.95), 18.307, 1e-3);
  EXPECT_NEAR(ChiSquareQuantileAnyDof(150, 0.025), 117.985, 2e-3);
  const ChiSquareInterval b = AverageChiSquareBounds(6, 25);
  EXPECT_LT(b.lower, 6.0);
  EXPECT_GT(b.upper, 6.0);
  EXPECT_THROW(ChiSquareQuantileAnyDof(0, 0.5), InvalidOptions);
}

TEST(Consistency, NormalisedErrorSquared) {
  Eigen::MatrixXd P(2, 2);
  P << 4.0, 0.0, 0.0, 0.25;
  Eigen::VectorXd e(2);
  e << 2.0, 0.5;
  EXPECT_NEAR(NormalisedErrorSquared(e, P), 2.0, 1e-12);
}

}  // namespace
}  // namespace mavis::fusion
