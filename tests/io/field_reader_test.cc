#include "mavis/io/field_reader.h"

#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kPath = "data.csv";

TEST(FieldReader, SplitsCommasAndTrims) {
  const FieldReader f(" 1, 2.5 ,abc\r", kPath, 3);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f.Int64(0), 1);
  EXPECT_DOUBLE_EQ(f.Double(1), 2.5);
  EXPECT_EQ(f.String(2), "abc");
}

TEST(FieldReader, SplitsRunsOfWhitespace) {
  const FieldReader f("1.0   2\t\t3 ", kPath, 1, ' ');
  ASSERT_EQ(f.size(), 3u);
  EXPECT_DOUBLE_EQ(f.Double(2), 3.0);
}

TEST(FieldReader, RejectsNanInfJunkAndNamesLineAndColumn) {
  const FieldReader f("1,nan,inf,2x,,1e999", kPath, 7);
  EXPECT_THAT([&] { f.Double(1); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("data.csv:7: column 2")));
  EXPECT_THROW(f.Double(2), InputError);
  EXPECT_THAT([&] { f.Double(3); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("'2x' is not a number")));
  EXPECT_THROW(f.Double(4), InputError);
  EXPECT_THROW(f.Double(5), InputError);
  EXPECT_THAT([&] { f.Double(6); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("missing column 7")));
  EXPECT_THAT([&] { f.ExpectSize(7); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("expected 7 fields, got 6")));
}

TEST(FieldReader, IntegersRejectFractionsAndOverflow) {
  const FieldReader f("12.5,99999999999999999999,-3", kPath, 2);
  EXPECT_THROW(f.Int64(0), InputError);
  EXPECT_THAT([&] { f.Int64(1); }, ::testing::ThrowsMessage<InputError>(HasSubstr("out of range")));
  EXPECT_EQ(f.Int64(2), -3);
}

TEST(FieldReader, SecondsAreParsedExactlyToNanoseconds) {
  const FieldReader f(
      "1403715273.262142976 1403715273.262143 1.403715529112143517e+09 1.038752e-01 "
      "0.0000000015 -2.5 7 1.0E+00 5e-10",
      kPath, 1, ' ');
  EXPECT_EQ(f.SecondsAsNs(0), 1403715273262142976);
  EXPECT_EQ(f.SecondsAsNs(1), 1403715273262143000);
  EXPECT_EQ(f.SecondsAsNs(2), 1403715529112143517);  // a double would lose ~100 ns here
  EXPECT_EQ(f.SecondsAsNs(3), 103875200);
  EXPECT_EQ(f.SecondsAsNs(4), 2);  // 1.5 ns rounds to 2
  EXPECT_EQ(f.SecondsAsNs(5), -2500000000);
  EXPECT_EQ(f.SecondsAsNs(6), 7000000000);
  EXPECT_EQ(f.SecondsAsNs(7), 1000000000);
  EXPECT_EQ(f.SecondsAsNs(8), 1);
}

TEST(FieldReader, SecondsRejectJunkAndOverflow) {
  const FieldReader f("1.2.3 abc 1e 1e+99 99999999999.0 . 1x", kPath, 4, ' ');
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_THROW(f.SecondsAsNs(i), InputError) << f.String(i);
  }
}

TEST(FieldReader, CommentAndBlankLines) {
  EXPECT_TRUE(IsCommentOrBlank(""));
  EXPECT_TRUE(IsCommentOrBlank("   \r"));
  EXPECT_TRUE(IsCommentOrBlank("  # header"));
  EXPECT_FALSE(IsCommentOrBlank("1,2"));
}

}  // namespace
}  // namespace mavis
