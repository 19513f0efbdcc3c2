// A point that becomes static hands its past views to the bundle adjustment window
// (RecordPastObservations, internal/system_state.h): each view goes into the record of the step
// that made it, once, and only where that step posed the camera.

#include <cstdint>
#include <deque>
#include <memory>
#include <utility>

#include <gtest/gtest.h>

#include "mavis/cameras/pinhole_camera.h"
#include "mavis/coslam/internal/system_state.h"

namespace mavis::coslam::internal {
namespace {

int Count(const FrameRecord& r, int camera, PointId id) {
  int n = 0;
  for (const auto& [p, xn] : r.observations[camera]) n += p == id ? 1 : 0;
  return n;
}

TEST(RecordPastObservations, AddsEachPastViewToTheRecordOfItsStepOnce) {
  SystemState s{CoSlamOptions{}};
  auto model = std::make_shared<PinholeCamera>(Eigen::Vector4d(450, 450, 319.5, 239.5), 640, 480);
  for (int c = 0; c < 2; ++c) {
    CameraSlot slot;
    slot.model = model;
    s.cameras.push_back(std::move(slot));
  }
  // Records of steps 5-9; camera 1 had no pose at step 7.
  for (int frame = 5; frame <= 9; ++frame) {
    FrameRecord r;
    r.frame = frame;
    r.pose_valid = {1, static_cast<char>(frame == 7 ? 0 : 1)};
    r.T_world_cam = {SE3d(), SE3d()};
    r.observations.resize(2);
    s.records.push_back(std::move(r));
  }
  const PointId id = 42;
  s.records[3].observations[0].emplace_back(id, Eigen::Vector2d(0.0, 0.0));  // step 8: recorded
  std::deque<TrackObservation> history;
  const std::pair<int, std::int64_t> views[] = {{0, 3}, {0, 6}, {1, 6}, {1, 7},
                                                {0, 7}, {0, 8}, {1, 10}};
  for (const auto& [camera, frame] : views) {
    // The principal point plus camera-specific pixels: xn = (uv - c) / f.
    history.push_back({camera, frame, Eigen::Vector2d(319.5 + 45.0 * (camera + 1), 239.5), {}});
  }
  RecordPastObservations(&s, id, history);

  EXPECT_EQ(Count(s.records[1], 0, id), 1);  // step 6
  EXPECT_EQ(Count(s.records[1], 1, id), 1);
  EXPECT_EQ(Count(s.records[2], 0, id), 1);  // step 7
  EXPECT_EQ(Count(s.records[2], 1, id), 0);  // camera 1 had no pose
  EXPECT_EQ(Count(s.records[3], 0, id), 1);  // step 8: not twice
  for (const FrameRecord& r : s.records) {
    if (r.frame == 5 || r.frame == 9) {
      EXPECT_EQ(Count(r, 0, id) + Count(r, 1, id), 0) << "step " << r.frame;
    }
  }
  // Normalised coordinates of the views' pixels.
  EXPECT_NEAR(s.records[1].observations[0].front().second.x(), 0.1, 1e-12);
  EXPECT_NEAR(s.records[1].observations[1].front().second.x(), 0.2, 1e-12);
  EXPECT_NEAR(s.records[1].observations[1].front().second.y(), 0.0, 1e-12);
}

}  // namespace
}  // namespace mavis::coslam::internal
