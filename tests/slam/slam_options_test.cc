#include "mavis/slam/slam_options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::slam {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(SlamOptions, DefaultsAreValid) { EXPECT_NO_THROW(SlamOptions{}.Check()); }

TEST(SlamOptions, NamesTheBadOption) {
  SlamOptions o;
  o.min_track_ratio = 1.5;
  EXPECT_THAT([&] { o.Check(); }, ThrowsMessage<InvalidOptions>(HasSubstr("min_track_ratio")));
  o = SlamOptions{};
  o.init_min_parallax_deg = 0.0;
  EXPECT_THAT([&] { o.Check(); },
              ThrowsMessage<InvalidOptions>(HasSubstr("init_min_parallax_deg")));
}

}  // namespace
}  // namespace mavis::slam
