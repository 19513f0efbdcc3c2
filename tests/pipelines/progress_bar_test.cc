#include "mavis/pipelines/progress_bar.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::pipelines {
namespace {

using ::testing::EndsWith;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

// Everything written to a temporary FILE*.
std::string Contents(std::FILE* file) {
  std::fflush(file);
  std::rewind(file);
  std::string text;
  for (int c; (c = std::fgetc(file)) != EOF;) text.push_back(static_cast<char>(c));
  return text;
}

TEST(FormatProgressLine, ShowsBarPercentRateAndEta) {
  EXPECT_EQ(FormatProgressLine(5.0, 20.0, 2.5, 10),
            "[##--------]  25%  5.0 / 20.0 s  2.50 sim-s/wall-s  ETA 0:06");
  EXPECT_EQ(FormatProgressLine(20.0, 20.0, 4.0, 4, "room"),
            "room [####] 100%  20.0 / 20.0 s  4.00 sim-s/wall-s  ETA 0:00");
}

TEST(FormatProgressLine, UnknownRateHasNoEtaAndFractionIsClamped) {
  EXPECT_EQ(FormatProgressLine(0.0, 10.0, 0.0, 4),
            "[----]   0%  0.0 / 10.0 s  - sim-s/wall-s  ETA -");
  EXPECT_THAT(FormatProgressLine(12.0, 10.0, 1.0, 4), StartsWith("[####] 100%"));
}

TEST(FormatDuration, MinutesAndHours) {
  EXPECT_EQ(FormatDuration(0.4), "0:00");
  EXPECT_EQ(FormatDuration(7.0), "0:07");
  EXPECT_EQ(FormatDuration(754.0), "12:34");
  EXPECT_EQ(FormatDuration(3723.0), "1:02:03");
  EXPECT_EQ(FormatDuration(-1.0), "-");
}

TEST(ProgressBar, ForcedBarRedrawsInPlaceAndEndsTheLine) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  {
    ProgressBar bar({.force = true, .stream = file, .width = 10, .min_interval_s = 0.0});
    EXPECT_TRUE(bar.active());
    bar.Update(1'000'000'000, 4'000'000'000);
    bar.Update(4'000'000'000, 4'000'000'000);
  }
  const std::string text = Contents(file);
  std::fclose(file);
  EXPECT_THAT(text, StartsWith("\r[##--------]  25%  1.0 / 4.0 s"));
  EXPECT_THAT(text, HasSubstr("\r[##########] 100%  4.0 / 4.0 s"));
  EXPECT_THAT(text, EndsWith("\n"));
}

TEST(ProgressBar, RateLimitsRedrawsButAlwaysDrawsTheEnd) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  ProgressBar bar({.force = true, .stream = file, .min_interval_s = 3600.0});
  for (int i = 1; i <= 100; ++i) bar.Update(i, 100);
  bar.Finish();
  const std::string text = Contents(file);
  std::fclose(file);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 2) << text;  // the first and the last
}

TEST(ProgressBar, SilentWhenTheStreamIsNotATerminal) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  {
    ProgressBar bar({.stream = file});
    EXPECT_FALSE(bar.active());
    bar.Update(1, 2);
    bar.Update(2, 2);
  }
  {
    ProgressBar disabled({.enabled = false, .force = true, .stream = file});
    EXPECT_FALSE(disabled.active());
    disabled.Update(2, 2);
  }
  EXPECT_EQ(Contents(file), "");
  std::fclose(file);
}

TEST(ProgressBarOptions, RejectsZeroWidth) {
  EXPECT_THAT([] { ProgressBar bar({.width = 0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("width")));
}

}  // namespace
}  // namespace mavis::pipelines
