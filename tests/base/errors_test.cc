#include "mavis/base/errors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mavis {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(InputError, NamesFileAndLine) {
  const InputError e("mav0/imu0/data.csv", 12, "column 3: 'abc' is not a number");
  EXPECT_STREQ(e.what(), "mav0/imu0/data.csv:12: column 3: 'abc' is not a number");
  EXPECT_EQ(e.line(), 12);
  EXPECT_EQ(e.message(), "column 3: 'abc' is not a number");
}

TEST(InputError, LineZeroMeansWholeFile) {
  EXPECT_STREQ(InputError("calib.yaml", 0, "cannot open file").what(),
               "calib.yaml: cannot open file");
}

TEST(MavisCheck, ThrowsLogicErrorWithLocationAndMessage) {
  const int n = 3;
  try {
    MAVIS_CHECK(n < 2, "keyframe {} of {}", n, 2);
    FAIL() << "no throw";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("errors_test.cc"));
    EXPECT_THAT(e.what(), HasSubstr("n < 2"));
    EXPECT_THAT(e.what(), HasSubstr("keyframe 3 of 2"));
  }
  EXPECT_NO_THROW(MAVIS_CHECK(n == 3));
}

TEST(CheckOption, NamesFieldValueAndBound) {
  const int max_features = 0;
  try {
    MAVIS_CHECK_OPTION_GT(max_features, 0);
    FAIL() << "no throw";
  } catch (const InvalidOptions& e) {
    EXPECT_STREQ(e.what(), "invalid option: max_features = 0, must be > 0");
  }
}

TEST(CheckOption, RejectsNan) {
  const double sigma = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MAVIS_CHECK_OPTION_GE(sigma, 0.0), InvalidOptions);
}

TEST(UserError, IsBaseOfInputErrorAndInvalidOptions) {
  EXPECT_THROW(throw InputError("a", 1, "b"), UserError);
  EXPECT_THROW(throw InvalidOptions("x"), UserError);
  try {
    throw InputError("f.yaml", 3, "bad");
  } catch (const UserError& e) {
    EXPECT_THAT(e.what(), StartsWith("f.yaml:3:"));
  }
}

}  // namespace
}  // namespace mavis
