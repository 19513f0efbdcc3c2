#include "mavis/fusion/chi_square.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::fusion {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(ChiSquare, QuantilesMatchTables) {
  // Values from any chi-square table.
  EXPECT_NEAR(ChiSquareQuantile(1, 0.95), 3.841459, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(2, 0.95), 5.991465, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(3, 0.95), 7.814728, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(1, 0.999), 10.827566, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(2, 0.999), 13.815511, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(3, 0.999), 16.266236, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(3, 0.05), 0.351846, 1e-6);
}

TEST(ChiSquare, CdfInvertsQuantile) {
  for (int dof = 1; dof <= 3; ++dof) {
    for (double p : {0.01, 0.5, 0.9, 0.99, 0.9999}) {
      EXPECT_NEAR(ChiSquareCdf(dof, ChiSquareQuantile(dof, p)), p, 1e-10) << dof << " " << p;
    }
  }
  EXPECT_EQ(ChiSquareCdf(2, -1.0), 0.0);
}

TEST(ChiSquare, RejectsBadArguments) {
  EXPECT_THAT([] { ChiSquareQuantile(4, 0.9); }, ThrowsMessage<InvalidOptions>(HasSubstr("dof")));
  EXPECT_THAT([] { ChiSquareQuantile(1, 1.0); },
              ThrowsMessage<InvalidOptions>(HasSubstr("probability")));
}

}  // namespace
}  // namespace mavis::fusion
