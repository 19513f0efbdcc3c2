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
  o = SlamOptions{};
  o.reloc_min_pnp_inliers = o.reloc_min_matches + 1;  // would accept what it should verify
  EXPECT_THAT([&] { o.Check(); },
              ThrowsMessage<InvalidOptions>(HasSubstr("reloc_min_pnp_inliers")));
  o = SlamOptions{};
  o.reinit_after_lost_s = -1.0;
  EXPECT_THAT([&] { o.Check(); }, ThrowsMessage<InvalidOptions>(HasSubstr("reinit_after_lost_s")));
}

TEST(SlamOptions, NamesBadRotationAndRescueOptions) {
  SlamOptions o;
  o.align_width_px = 8;  // too small an image to align
  EXPECT_THAT([&] { o.Check(); }, ThrowsMessage<InvalidOptions>(HasSubstr("align_width_px")));
  o = SlamOptions{};
  o.derotate_min_angle_deg = -1.0;
  EXPECT_THAT([&] { o.Check(); },
              ThrowsMessage<InvalidOptions>(HasSubstr("derotate_min_angle_deg")));
  o = SlamOptions{};
  o.rescue_min_inliers = o.min_pose_inliers - 1;  // would keep frames tracking refuses
  EXPECT_THAT([&] { o.Check(); }, ThrowsMessage<InvalidOptions>(HasSubstr("rescue_min_inliers")));
  o = SlamOptions{};
  o.rescue_radius_px = 0.0;
  EXPECT_THAT([&] { o.Check(); }, ThrowsMessage<InvalidOptions>(HasSubstr("rescue_radius_px")));
}

}  // namespace
}  // namespace mavis::slam
