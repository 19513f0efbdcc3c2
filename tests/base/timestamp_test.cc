#include "mavis/base/timestamp.h"

#include <gtest/gtest.h>

namespace mavis {
namespace {

TEST(Timestamp, SecondsRoundTripWithinHalfMicrosecondAtEurocEpoch) {
  const Timestamp t_ns = 1403715273262142976;
  EXPECT_LE(std::llabs(FromSeconds(ToSeconds(t_ns)) - t_ns), 500);
}

TEST(Timestamp, DifferencesAreExact) {
  const Timestamp a = 1403715273262142976;
  const Timestamp b = 1403715273312143104;
  EXPECT_DOUBLE_EQ(ToSeconds(b - a), 0.050000128);
}

TEST(Timestamp, FormatSecondsIsExact) {
  EXPECT_EQ(FormatSeconds(1403715273262142976), "1403715273.262142976");
  EXPECT_EQ(FormatSeconds(5), "0.000000005");
  EXPECT_EQ(FormatSeconds(-1'500'000'000), "-1.500000000");
  EXPECT_EQ(FormatSeconds(0), "0.000000000");
}

TEST(Timestamp, FromMilliseconds) { EXPECT_EQ(FromMilliseconds(1500), 1'500'000'000); }

}  // namespace
}  // namespace mavis
