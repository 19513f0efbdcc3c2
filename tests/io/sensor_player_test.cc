#include "mavis/io/sensor_player.h"

#include <filesystem>
#include <map>
#include <memory>
#include <variant>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "euroc_test_data.h"
#include "mavis/base/errors.h"
#include "test_support.h"

namespace mavis::io {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::TestTempDir;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// 'i' IMU, 'g' ground truth, 'p' position, 'r' range, 'a' altitude, 'n' navdata, '0'/'1' camera
// index.
char Code(const Measurement& m) {
  if (std::holds_alternative<ImuSample>(m)) return 'i';
  if (std::holds_alternative<GroundTruthSample>(m)) return 'g';
  if (std::holds_alternative<PositionSample>(m)) return 'p';
  if (std::holds_alternative<RangeSample>(m)) return 'r';
  if (std::holds_alternative<AltitudeSample>(m)) return 'a';
  if (std::holds_alternative<NavdataSample>(m)) return 'n';
  if (const auto* f = std::get_if<ImageFrame>(&m)) return static_cast<char>('0' + f->camera_index);
  return '?';
}

std::vector<Measurement> PlayAll(SensorPlayer& player) {
  std::vector<Measurement> out;
  while (auto m = player.Next()) out.push_back(std::move(*m));
  return out;
}

std::shared_ptr<const EurocDataset> Small(const std::string& name,
                                          const testing::SmallEurocSpec& spec = {}) {
  return std::make_shared<const EurocDataset>(
      ReadEurocDataset(testing::WriteSmallEuroc(TestTempDir() / name, spec)));
}

TEST(SensorPlayer, MergesAllStreamsInTimeOrderWithImuFirstAtTies) {
  const auto dataset = Small("order");
  SensorPlayer player(dataset);
  EXPECT_EQ(player.first_ns(), testing::kT0);
  EXPECT_EQ(player.num_remaining(), 10u + 10u + 100u + 50u);
  const std::vector<Measurement> all = PlayAll(player);
  ASSERT_EQ(all.size(), 170u);
  EXPECT_EQ(player.num_emitted(), 170u);
  EXPECT_EQ(player.num_remaining(), 0u);
  for (std::size_t i = 1; i < all.size(); ++i) {
    ASSERT_LE(TimestampOf(all[i - 1]), TimestampOf(all[i])) << i;
  }
  // t0: IMU, cam0, cam1 share the stamp; ground truth starts 1 ms later.
  std::string head;
  for (int i = 0; i < 5; ++i) head += Code(all[i]);
  EXPECT_EQ(head, "i01gi");
  // Every frame comes with its image (filled with 10 * camera + frame).
  int frames = 0;
  for (const Measurement& m : all) {
    if (const auto* f = std::get_if<ImageFrame>(&m)) {
      const int k = static_cast<int>((f->t_ns - testing::kT0) / testing::kCameraPeriodNs);
      ASSERT_FALSE(f->image.empty());
      EXPECT_EQ(f->image.at<std::uint8_t>(0, 0), 10 * f->camera_index + k);
      ++frames;
    }
  }
  EXPECT_EQ(frames, 20);
  EXPECT_FALSE(player.Next().has_value());
}

TEST(SensorPlayer, PlaysLeicaPositionFixesInOrder) {
  const fs::path dir = testing::WriteSmallEuroc(TestTempDir() / "leica", {.num_frames = 2});
  testing::WriteText(dir / "mav0" / "leica0" / "sensor.yaml",
                     "sensor_type: position\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0.1, "
                     "0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\nrate_hz: 20\n");
  // Fixes at t0 (ties with IMU and cameras) and t0 + 2 ms.
  testing::WriteText(dir / "mav0" / "leica0" / "data.csv",
                     fmt::format("#timestamp,x,y,z\n{},1,2,3\n{},1.5,2,3\n", testing::kT0,
                                 testing::kT0 + 2'000'000));
  const auto dataset = std::make_shared<const EurocDataset>(ReadEurocDataset(dir));
  ASSERT_EQ(dataset->positions.size(), 1u);
  SensorPlayer player(dataset);
  const std::vector<Measurement> all = PlayAll(player);
  std::string head;
  for (int i = 0; i < 6; ++i) head += Code(all[i]);
  // t0: IMU, then the position fix, then the cameras; ground truth at t0 + 1 ms; IMU at + 5 ms.
  EXPECT_EQ(head, "ip01gp");
  const auto* fix = std::get_if<PositionSample>(&all[5]);
  ASSERT_NE(fix, nullptr);
  EXPECT_EQ(fix->t_ns, testing::kT0 + 2'000'000);
  EXPECT_DOUBLE_EQ(fix->p_world_sensor.x(), 1.5);

  SensorPlayer skipping(dataset, {.skip_streams = {"leica0"}});
  for (const Measurement& m : PlayAll(skipping)) EXPECT_NE(Code(m), 'p');
}

TEST(SensorPlayer, InterleavesSonarAltimeterAndNavdataInTimeOrder) {
  const auto dataset = std::make_shared<const EurocDataset>(
      ReadEurocDataset(testing::WriteExtendedEuroc(TestTempDir() / "extended") / "mav0"));
  SensorPlayer player(dataset, {.load_images = false});
  // 80 IMU, 8 frames, 10 ranges, 20 altitudes, 4 navdata; depth is not played.
  EXPECT_EQ(player.num_remaining(), 80u + 8u + 10u + 20u + 4u);
  const std::vector<Measurement> all = PlayAll(player);
  ASSERT_EQ(all.size(), 122u);
  std::map<char, int> counts;
  for (std::size_t i = 0; i < all.size(); ++i) {
    ++counts[Code(all[i])];
    if (i > 0) {
      ASSERT_LE(TimestampOf(all[i - 1]), TimestampOf(all[i])) << i;
    }
  }
  EXPECT_EQ(counts['r'], 10);
  EXPECT_EQ(counts['a'], 20);
  EXPECT_EQ(counts['n'], 4);
  EXPECT_EQ(counts['0'], 8);
  // t0 holds one of each: IMU, range, altitude, navdata, then the camera. Then IMU at +5, +10,
  // +15 ms, IMU and altitude at +20 ms, ..., IMU, range and altitude at +40 ms.
  std::string head;
  for (int i = 0; i < 16; ++i) head += Code(all[i]);
  EXPECT_EQ(head, "iran0iiiiaiiiira");
  // The samples are the dataset's, in order.
  std::vector<RangeSample> ranges;
  std::vector<NavdataSample> navdata;
  for (const Measurement& m : all) {
    if (const auto* r = std::get_if<RangeSample>(&m)) ranges.push_back(*r);
    if (const auto* n = std::get_if<NavdataSample>(&m)) navdata.push_back(*n);
  }
  ASSERT_EQ(ranges.size(), 10u);
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    EXPECT_EQ(ranges[i].t_ns, dataset->ranges[0].samples[i].t_ns);
    EXPECT_EQ(ranges[i].range_m, dataset->ranges[0].samples[i].range_m);
    EXPECT_EQ(ranges[i].valid, i != 3 && i != 7);
  }
  ASSERT_EQ(navdata.size(), 4u);
  EXPECT_EQ(navdata[2].t_ns, testing::kT0 + 2 * testing::kNavdataPeriodNs);
  EXPECT_DOUBLE_EQ(navdata[2].rpy_rad.z(), 0.6);

  // New streams can be skipped by name; so can the depth folder, which is not played anyway.
  SensorPlayer skipping(
      dataset, {.skip_streams = {"sonar0", "navdata0", "cam0_depth"}, .load_images = false});
  std::map<char, int> skipped_counts;
  for (const Measurement& m : PlayAll(skipping)) ++skipped_counts[Code(m)];
  EXPECT_EQ(skipped_counts.count('r'), 0u);
  EXPECT_EQ(skipped_counts.count('n'), 0u);
  EXPECT_EQ(skipped_counts['a'], 20);

  // A window: [t0 + 0.1 s, t0 + 0.2 s) holds ranges 3..4, altitudes 5..9, navdata 1.
  SensorPlayer window(dataset, {.start_offset_s = 0.1, .stop_offset_s = 0.2, .load_images = false});
  std::map<char, int> window_counts;
  for (const Measurement& m : PlayAll(window)) ++window_counts[Code(m)];
  EXPECT_EQ(window_counts['r'], 2);
  EXPECT_EQ(window_counts['a'], 5);
  EXPECT_EQ(window_counts['n'], 1);
}

TEST(SensorPlayer, StartOffsetAndStopWindow) {
  const auto dataset = Small("window");
  // [t0 + 0.1 s, t0 + 0.2 s): IMU 20, frames 2 per camera, ground truth 20 (t0 + 1 ms + 5k ms).
  SensorPlayer player(dataset, {.start_offset_s = 0.1, .stop_offset_s = 0.2});
  EXPECT_EQ(player.start_ns(), testing::kT0 + 100'000'000);
  EXPECT_EQ(player.stop_ns(), testing::kT0 + 200'000'000);
  EXPECT_EQ(player.PeekTimestamp(), testing::kT0 + 100'000'000);
  const auto all = PlayAll(player);
  std::map<char, int> counts;
  for (const auto& m : all) {
    ++counts[Code(m)];
    EXPECT_GE(TimestampOf(m), player.start_ns());
    EXPECT_LT(TimestampOf(m), player.stop_ns());
  }
  EXPECT_EQ(counts['i'], 20);
  EXPECT_EQ(counts['g'], 20);
  EXPECT_EQ(counts['0'], 2);
  EXPECT_EQ(counts['1'], 2);
  EXPECT_EQ(Code(all.front()), 'i');
}

TEST(SensorPlayer, AbsoluteStartAndStop) {
  const auto dataset = Small("absolute");
  const Timestamp start = testing::kT0 + 3 * testing::kCameraPeriodNs;
  SensorPlayer player(dataset, {.start_ns = start, .stop_ns = start + 1});
  const auto all = PlayAll(player);
  ASSERT_EQ(all.size(), 3u);  // IMU, cam0, cam1 at exactly `start`
  EXPECT_EQ(Code(all[0]), 'i');
  EXPECT_EQ(Code(all[1]), '0');
  EXPECT_EQ(Code(all[2]), '1');
}

TEST(SensorPlayer, SkipsStreamsAndCanLeaveImagesUnread) {
  const auto dataset = Small("skip");
  SensorPlayer player(
      dataset, {.skip_streams = {"cam0", "state_groundtruth_estimate0"}, .load_images = false});
  std::map<char, int> counts;
  for (const auto& m : PlayAll(player)) {
    ++counts[Code(m)];
    if (const auto* f = std::get_if<ImageFrame>(&m)) {
      EXPECT_TRUE(f->image.empty());
    }
  }
  EXPECT_EQ(counts.size(), 2u);
  EXPECT_EQ(counts['i'], 100);
  EXPECT_EQ(counts['1'], 10);
  EXPECT_THAT([&] { SensorPlayer bad(dataset, {.skip_streams = {"cam7"}}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("no stream 'cam7'")));
}

TEST(SensorPlayer, ReadsImagesOnlyWhenEmitted) {
  const auto dataset = Small("lazy");
  // Break the last cam0 image: everything before it plays, then its read names the file.
  testing::WriteText(dataset->cameras[0].frames.back().image_path, "broken");
  SensorPlayer player(dataset, {.skip_streams = {"imu0", "state_groundtruth_estimate0"}});
  for (int i = 0; i < 18; ++i) ASSERT_TRUE(player.Next().has_value());
  EXPECT_THAT([&] { player.Next(); },
              ThrowsMessage<InputError>(HasSubstr("cam0/data.csv:11: image")));
}

TEST(SensorPlayer, RejectsBadOptions) {
  const auto dataset = Small("options");
  EXPECT_THROW(SensorPlayer(dataset, {.start_offset_s = -1.0}), InvalidOptions);
  EXPECT_THROW(SensorPlayer(dataset, {.start_offset_s = 2.0, .stop_offset_s = 1.0}),
               InvalidOptions);
  EXPECT_THROW(SensorPlayer(dataset, {.start_ns = 10, .stop_ns = 10}), InvalidOptions);
}

TEST(SensorPlayer, PlaysTheSharedSample) {
  const fs::path dir = SharedDataDir() / "euroc_v1_01_micro";
  if (!fs::exists(dir / "mav0")) GTEST_SKIP() << "no EuRoC sample at " << dir;
  const auto dataset = std::make_shared<const EurocDataset>(ReadEurocDataset(dir));
  SensorPlayer player(dataset, {.stop_offset_s = 1.0, .load_images = false});
  std::map<char, int> counts;
  Timestamp last = 0;
  for (const auto& m : PlayAll(player)) {
    ++counts[Code(m)];
    EXPECT_GE(TimestampOf(m), last);
    last = TimestampOf(m);
  }
  // Real stamps jitter by ~100 ns around the nominal 5 ms / 50 ms grid.
  EXPECT_NEAR(counts['i'], 200, 1);
  EXPECT_NEAR(counts['0'], 20, 1);
  EXPECT_EQ(counts['0'], counts['1']);
}

}  // namespace
}  // namespace mavis::io
