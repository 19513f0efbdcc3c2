#include "mavis/slam/map_io.h"

#include <sstream>

#include <opencv2/core.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"

namespace mavis::slam {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

Map SmallMap() {
  Rng rng(3);
  Map map;
  for (int k = 0; k < 3; ++k) {
    Keyframe kf;
    kf.id = map.next_keyframe_id++;
    kf.t_ns = 1'000'000'000 + k * 50'000'000;
    kf.T_map_cam = SE3d(SO3d::Exp(rng.Gaussian3(0.2)), rng.Gaussian3(1.0));
    for (int i = 0; i < 5; ++i) {
      KeyframeObservation o;
      o.uv_px = Eigen::Vector2d(rng.Uniform(0, 640), rng.Uniform(0, 480));
      o.xn = Eigen::Vector2d(rng.Gaussian(), rng.Gaussian());
      o.track_id = 10 + i;
      o.grey = static_cast<std::uint8_t>(i * 40);
      kf.observations.push_back(o);
    }
    kf.thumbnail = cv::Mat(75, 100, CV_32F, cv::Scalar(1.5f));
    kf.descriptors = cv::Mat(2, 32, CV_8U, cv::Scalar(7));
    kf.descriptor_index = {1, 3};
    kf.IndexTracks();
    map.keyframes.emplace(kf.id, kf);
  }
  for (int i = 0; i < 5; ++i) {
    MapPoint p;
    p.id = map.next_point_id++;
    p.point_map = rng.Gaussian3(2.0);
    p.covariance = Eigen::Matrix3d::Identity() * 0.01 * (i + 1);
    p.first_seen_ns = 1'000'000'000;
    p.num_good_frames = i;
    for (auto& [id, kf] : map.keyframes) {
      kf.observations[i].point_id = p.id;
      p.observations.push_back({id, i});
    }
    map.points.emplace(p.id, p);
  }
  return map;
}

std::string Serialise(const Map& map) {
  std::ostringstream out;
  WriteMap(map, {640, 480}, out);
  return out.str();
}

TEST(MapIo, RoundTripKeepsEverything) {
  const Map map = SmallMap();
  std::istringstream in(Serialise(map));
  Map back;
  const MapFileHeader header = ReadMap(in, "test.map", &back);
  EXPECT_EQ(header.camera_width, 640);
  EXPECT_EQ(header.camera_height, 480);
  ASSERT_EQ(back.keyframes.size(), map.keyframes.size());
  ASSERT_EQ(back.points.size(), map.points.size());
  EXPECT_EQ(back.next_point_id, map.next_point_id);
  for (const auto& [id, kf] : map.keyframes) {
    const Keyframe& b = back.keyframes.at(id);
    EXPECT_EQ(b.t_ns, kf.t_ns);
    EXPECT_LT((b.T_map_cam.inverse() * kf.T_map_cam).Log().norm(), 1e-12);
    ASSERT_EQ(b.observations.size(), kf.observations.size());
    EXPECT_EQ(b.observations[2].point_id, kf.observations[2].point_id);
    EXPECT_EQ(b.observations[4].uv_px, kf.observations[4].uv_px);
    EXPECT_EQ(b.FindTrack(12), 2);
    EXPECT_EQ(cv::norm(b.thumbnail, kf.thumbnail), 0.0);
    EXPECT_EQ(cv::norm(b.descriptors, kf.descriptors), 0.0);
    EXPECT_EQ(b.descriptor_index, kf.descriptor_index);
  }
  for (const auto& [id, p] : map.points) {
    const MapPoint& b = back.points.at(id);
    EXPECT_EQ(b.point_map, p.point_map);
    EXPECT_EQ(b.covariance, p.covariance);
    EXPECT_EQ(b.observations.size(), p.observations.size());
    EXPECT_EQ(b.num_good_frames, p.num_good_frames);
  }
}

TEST(MapIo, TruncatedDataNamesWhereItEnds) {
  const std::string bytes = Serialise(SmallMap());
  for (size_t cut : {size_t{4}, size_t{20}, bytes.size() / 3, bytes.size() / 2, bytes.size() - 3}) {
    std::istringstream in(bytes.substr(0, cut));
    Map back;
    EXPECT_THAT([&] { ReadMap(in, "cut.map", &back); },
                ThrowsMessage<InputError>(HasSubstr("cut.map: truncated")))
        << "cut at " << cut;
  }
}

TEST(MapIo, ForeignDataIsRejected) {
  std::istringstream in(std::string("ply\nformat ascii 1.0\nelement vertex 3\n"));
  Map back;
  EXPECT_THAT([&] { ReadMap(in, "x.ply", &back); },
              ThrowsMessage<InputError>(HasSubstr("not a mavis slam map")));
}

TEST(MapIo, OtherVersionIsRejected) {
  std::string bytes = Serialise(SmallMap());
  bytes[8] = 9;  // the version follows the 8 magic bytes
  std::istringstream in(bytes);
  Map back;
  EXPECT_THAT([&] { ReadMap(in, "v.map", &back); },
              ThrowsMessage<InputError>(HasSubstr("version 9")));
}

TEST(MapIo, BrokenCrossReferenceIsRejected) {
  Map map = SmallMap();
  map.points.begin()->second.observations[0].index = 3;  // keyframe observation 3 is not it
  std::istringstream in(Serialise(map));
  Map back;
  EXPECT_THAT([&] { ReadMap(in, "r.map", &back); },
              ThrowsMessage<InputError>(HasSubstr("does not refer back")));
}

}  // namespace
}  // namespace mavis::slam
