#include "mavis/eval/error_statistics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace mavis::eval {
namespace {

TEST(ErrorStatistics, MatchesHandComputedValuesForAnEvenCount) {
  const ErrorStatistics s = ComputeErrorStatistics({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.sse, 30.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);           // mean of the middle two, as numpy
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population std (ddof = 0), as numpy
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 4.0);
}

TEST(ErrorStatistics, OddCountTakesTheMiddleValue) {
  const ErrorStatistics s = ComputeErrorStatistics({5.0, 0.5, 2.0});
  EXPECT_EQ(s.median, 2.0);
  EXPECT_EQ(s.min, 0.5);
  EXPECT_EQ(s.max, 5.0);
}

TEST(ErrorStatistics, StdOfEqualErrorsIsZeroNotNan) {
  // sqrt(sse / n - mean^2) can take the root of a negative rounding residue here.
  const ErrorStatistics s = ComputeErrorStatistics(std::vector<double>(1000, 0.1));
  EXPECT_GE(s.std, 0.0);
  EXPECT_LT(s.std, 1e-14);
  EXPECT_NEAR(s.rmse, 0.1, 1e-15);
}

TEST(ErrorStatistics, EmptyGivesZeros) {
  const ErrorStatistics s = ComputeErrorStatistics({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.rmse, 0.0);
  EXPECT_EQ(s.max, 0.0);
}

}  // namespace
}  // namespace mavis::eval
