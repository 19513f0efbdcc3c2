// PointRefinder on a rendered room with known geometry: the points of a keyframe that no track
// carries are found again in a later view at their true pixels; tracked points and points
// behind the camera are not candidates.

#include "mavis/slam/internal/point_refinder.h"

#include <algorithm>
#include <limits>
#include <unordered_set>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mavis/slam/internal/image_descriptors.h"
#include "synthetic_room.h"

namespace mavis::slam::internal {
namespace {

using slam::testing::ForwardCamera;
using slam::testing::SyntheticRoom;

// Where the ray from `origin` along `dir` leaves the room [-4, 4] x [-4, 4] x [0, 3].
Eigen::Vector3d HitRoom(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d lo(-4.0, -4.0, 0.0), hi(4.0, 4.0, 3.0);
  double t = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (dir[a] > 1e-12) t = std::min(t, (hi[a] - origin[a]) / dir[a]);
    if (dir[a] < -1e-12) t = std::min(t, (lo[a] - origin[a]) / dir[a]);
  }
  return origin + t * dir;
}

struct Scene {
  PinholeCamera camera{Eigen::Vector4d(400.0, 400.0, 320.0, 240.0), 640, 480};
  SyntheticRoom room{7};
  SE3d T_world_kf = ForwardCamera(Eigen::Vector3d(0.0, 0.0, 1.5), 0.0);
  Map map;

  // One keyframe whose corners are all mapped (the world frame is the map frame).
  Scene() {
    const cv::Mat image = room.Render(camera, T_world_kf);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(image, corners, 300, 0.01, 12.0);
    std::vector<Eigen::Vector2d> uv;
    for (const cv::Point2f& c : corners) uv.emplace_back(c.x, c.y);
    Keyframe kf;
    kf.id = map.next_keyframe_id++;
    kf.T_map_cam = T_world_kf;
    kf.descriptors = DescribeAt(image, uv, &kf.descriptor_index);
    for (int i = 0; i < static_cast<int>(uv.size()); ++i) {
      Eigen::Vector3d ray;
      EXPECT_TRUE(camera.Unproject(uv[i], &ray));
      MapPoint p;
      p.id = map.next_point_id++;
      p.point_map = HitRoom(T_world_kf.translation(), T_world_kf.rotation() * ray.normalized());
      p.observations = {{kf.id, i}};
      KeyframeObservation obs;
      obs.uv_px = uv[i];
      obs.xn = ray.head<2>();
      obs.track_id = static_cast<features::TrackId>(i + 1);
      obs.point_id = p.id;
      kf.observations.push_back(obs);
      map.points.emplace(p.id, p);
    }
    kf.IndexTracks();
    map.keyframes.emplace(kf.id, std::move(kf));
  }
};

TEST(PointRefinder, FindsUntrackedPointsAgainAtTheirTruePixels) {
  Scene scene;
  SlamOptions options;
  PointRefinder refinder(options, &scene.camera);
  const RefindCandidates candidates = refinder.Collect(scene.map, {});
  ASSERT_GT(candidates.point_ids.size(), 150u);

  // 12 cm sideways, 8 cm ahead and 2 deg of yaw later.
  const SE3d T_world_cur = ForwardCamera(Eigen::Vector3d(0.08, 0.12, 1.5), 0.035);
  const cv::Mat image = scene.room.Render(scene.camera, T_world_cur);
  const SE3d T_cur_map = T_world_cur.inverse();
  const std::vector<RefoundPoint> found = refinder.Match(candidates, T_cur_map, image, {});
  int in_view = 0;
  for (const Eigen::Vector3d& p : candidates.points_map) {
    Eigen::Vector2d uv;
    in_view += scene.camera.Project(T_cur_map * p, &uv) && scene.camera.InImage(uv, 20.0);
  }
  EXPECT_GT(static_cast<int>(found.size()), in_view / 3) << found.size() << " of " << in_view;
  // A match is seeded at the point's projection (exact here: the true pose); its FAST corner may
  // lie a pixel or two from the corner the keyframe tracked, a wrong association further off.
  int wrong = 0;
  std::vector<double> errors;
  std::unordered_set<MapPointId> seen;
  for (const RefoundPoint& f : found) {
    EXPECT_TRUE(seen.insert(f.point_id).second) << "point " << f.point_id << " twice";
    Eigen::Vector2d truth;
    ASSERT_TRUE(
        scene.camera.Project(T_cur_map * scene.map.FindPoint(f.point_id)->point_map, &truth));
    EXPECT_LT((truth - f.uv_px).norm(), 1e-6);
    errors.push_back((truth - f.corner_uv_px).norm());
    wrong += errors.back() > 4.0 ? 1 : 0;
  }
  EXPECT_LE(wrong, static_cast<int>(found.size()) / 20) << wrong << " of " << found.size();
  // No two matches closer than the tracks' minimum distance.
  for (std::size_t a = 0; a < found.size(); ++a) {
    for (std::size_t b = a + 1; b < found.size(); ++b) {
      EXPECT_GE((found[a].uv_px - found[b].uv_px).norm(), options.tracker.min_track_distance_px);
    }
  }
}

TEST(PointRefinder, SkipsTrackedPointsOccupiedPixelsAndPointsBehind) {
  Scene scene;
  SlamOptions options;
  PointRefinder refinder(options, &scene.camera);
  std::unordered_set<MapPointId> tracked;
  for (const auto& [id, p] : scene.map.points) {
    if (id % 2 == 0) tracked.insert(id);
  }
  const RefindCandidates candidates = refinder.Collect(scene.map, tracked);
  for (MapPointId id : candidates.point_ids) EXPECT_EQ(tracked.count(id), 0u);
  // Every untracked point with a descriptor (corners at the border have none).
  EXPECT_LE(candidates.point_ids.size(), scene.map.points.size() - tracked.size());
  EXPECT_GE(candidates.point_ids.size(), (scene.map.points.size() - tracked.size()) * 3 / 4);

  // Same view, every keyframe corner occupied by a live track: nothing to seed.
  const cv::Mat image = scene.room.Render(scene.camera, scene.T_world_kf);
  std::vector<Eigen::Vector2d> occupied;
  for (const KeyframeObservation& obs : scene.map.keyframes.begin()->second.observations) {
    occupied.push_back(obs.uv_px);
  }
  const std::vector<RefoundPoint> none =
      refinder.Match(candidates, scene.T_world_kf.inverse(), image, occupied);
  for (const RefoundPoint& f : none) {
    double nearest = 1e9;
    for (const Eigen::Vector2d& uv : occupied) nearest = std::min(nearest, (uv - f.uv_px).norm());
    EXPECT_GE(nearest, options.tracker.min_track_distance_px);
  }
  // The same without occupied pixels: found again (where they were).
  EXPECT_GT(refinder.Match(candidates, scene.T_world_kf.inverse(), image, {}).size(),
            candidates.point_ids.size() / 2);

  // Turned around: every point is behind the camera.
  const SE3d T_world_back = ForwardCamera(Eigen::Vector3d(0.0, 0.0, 1.5), 3.14159);
  const cv::Mat back = scene.room.Render(scene.camera, T_world_back);
  EXPECT_TRUE(refinder.Match(candidates, T_world_back.inverse(), back, {}).empty());
}

}  // namespace
}  // namespace mavis::slam::internal
