// The map merge of two camera groups (map_merge.h): duplicates by proximity, the cross-group
// PnP evidence, and the merge on a hand-built map where the second group's copy of the shared
// structure and its camera have drifted by a known similarity.

#include "mavis/coslam/internal/map_merge.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "co_slam_synthetic_scene.h"
#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/cameras/pinhole_camera.h"

namespace mavis::coslam {
namespace {

Sim3d Drift() {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  return Sim3d(1.06, SO3d(Eigen::Quaterniond(Eigen::AngleAxisd(4.0 * M_PI / 180.0, axis))),
               Eigen::Vector3d(0.35, -0.2, 0.1));
}

cv::Mat RandomDescriptor(Rng* rng) {
  cv::Mat d(1, 32, CV_8U);
  for (int b = 0; b < 32; ++b) d.at<std::uint8_t>(0, b) = rng->NextU64() & 0xff;
  return d;
}

cv::Mat Flip(const cv::Mat& d, int bits, Rng* rng) {
  cv::Mat out = d.clone();
  for (int k = 0; k < bits; ++k) {
    const int b = static_cast<int>(rng->UniformInt(0, 255));
    out.at<std::uint8_t>(0, b / 8) ^= static_cast<std::uint8_t>(1u << (b % 8));
  }
  return out;
}

TEST(FindDuplicatesByProximity, PairsCloseSimilarPointsOnceEach) {
  Rng rng(9);
  std::vector<Eigen::Vector3d> a, b;
  cv::Mat da, db;
  for (int i = 0; i < 50; ++i) {
    a.emplace_back(0.5 * i, 0.0, 5.0);
    da.push_back(RandomDescriptor(&rng));
  }
  // b: 0-19 duplicates of a (2 cm off, similar descriptors); 20-29 close to a but another
  // appearance; 30-39 similar appearance but 0.3 m away; 40: a second copy of a[0].
  for (int j = 0; j < 20; ++j) {
    b.push_back(a[j] + Eigen::Vector3d(0.02, 0.0, 0.0));
    db.push_back(Flip(da.row(j), 10, &rng));
  }
  for (int j = 20; j < 30; ++j) {
    b.push_back(a[j] + Eigen::Vector3d(0.0, 0.02, 0.0));
    db.push_back(RandomDescriptor(&rng));
  }
  for (int j = 30; j < 40; ++j) {
    b.push_back(a[j] + Eigen::Vector3d(0.0, 0.3, 0.0));
    db.push_back(Flip(da.row(j), 10, &rng));
  }
  b.push_back(a[0] + Eigen::Vector3d(0.05, 0.0, 0.0));
  db.push_back(Flip(da.row(0), 10, &rng));
  const std::vector<double> radius(b.size(), 0.1);
  const auto pairs = FindDuplicatesByProximity(a, da, b, db, radius, 50);
  ASSERT_EQ(pairs.size(), 20u);
  for (const auto& [i, j] : pairs) EXPECT_EQ(i, j);  // the closer copy of a[0] wins
}

// A map of two groups (camera 0 and camera 1) that mapped apart: each holds its own copy of the
// structure both see now; camera 1's copy, its own points and its pose are off by Drift().
struct TwoGroupMap {
  explicit TwoGroupMap(const CoSlamOptions& options = {}) : s(options) {
    auto model = std::make_shared<PinholeCamera>(Eigen::Vector4d(450, 450, 319.5, 239.5), 640, 480);
    truth_T_world_cam = {testing::LookAt({0.0, -6.0, 1.2}, {0.0, 0.0, 1.0}),
                         testing::LookAt({0.8, -6.0, 1.2}, {0.4, 0.0, 1.0})};
    for (int c = 0; c < 2; ++c) {
      internal::CameraSlot slot;
      slot.model = model;
      slot.state = CameraState::kTracking;
      slot.has_data = true;
      slot.pose_valid = true;
      slot.T_world_cam = c == 0 ? truth_T_world_cam[0] : drift.TransformPose(truth_T_world_cam[1]);
      slot.T_world_cam_previous = slot.T_world_cam;
      slot.has_previous = true;
      s.cameras.push_back(std::move(slot));
    }
    for (const internal::CameraSlot& c : s.cameras) s.camera_ptrs.push_back(c.model.get());
    s.frame = 50;
    s.initialised = true;
    Rng rng(11);
    // 120 shared structures, 60 seen by camera 0 only, 60 by camera 1 only.
    for (int i = 0; i < 240; ++i) {
      const Eigen::Vector3d p(rng.Uniform(-3, 3), rng.Uniform(-1, 2), rng.Uniform(0, 2.5));
      const cv::Mat d = RandomDescriptor(&rng);
      const bool seen0 = i < 180, seen1 = i < 120 || i >= 180;
      std::vector<int> cams;
      if (seen0) cams.push_back(0);
      if (seen1) cams.push_back(1);
      for (int c : cams) {
        internal::CameraSlot& cam = s.cameras[c];
        Eigen::Vector2d uv;
        EXPECT_TRUE(cam.model->Project(truth_T_world_cam[c].inverse() * p, &uv));
        uv += Eigen::Vector2d(rng.Gaussian(0, 0.5), rng.Gaussian(0, 0.5));
        const Eigen::Vector3d p_est = (c == 0 ? p : drift * p) + rng.Gaussian3(0.01);
        PointEstimate e;
        e.p_world = p_est;
        e.covariance = Eigen::Matrix3d::Identity() * 1e-4;
        const PointId id = s.AddPoint(e, MapPointState::kStatic);
        internal::MapPoint& mp = s.points.at(id);
        mp.descriptor = Flip(d, 8, &rng);
        mp.seen_cameras = {c};
        mp.seen_uv = {uv};
        mp.num_cameras_now = 1;
        const FeatureTrackId track = static_cast<FeatureTrackId>(i) + 1;
        cam.features.track_ids.push_back(track);
        cam.features.uv_px.push_back(uv);
        cam.features.descriptors.push_back(Flip(d, 8, &rng));
        internal::TrackRecord r;
        r.point = id;
        r.feature_index = cam.features.size() - 1;
        cam.tracks.emplace(track, std::move(r));
        truth_of_point[id] = p;
        if (c == 1 && i < 120) duplicates_of_camera1.push_back(id);
      }
    }
    previous.groups = {{0, {0}}, {1, {1}}};
    previous.group_of_camera = {0, 1};
    s.groups.groups = {{0, {0, 1}}};
    s.groups.group_of_camera = {0, 0};
    GroupEvent merge;
    merge.kind = GroupEvent::Kind::kMerge;
    merge.from_group_ids = {0, 1};
    merge.to_group_ids = {0};
    s.groups.events = {merge};
  }

  Sim3d drift = Drift();
  internal::SystemState s;
  std::vector<SE3d> truth_T_world_cam;
  std::map<PointId, Eigen::Vector3d> truth_of_point;
  std::vector<PointId> duplicates_of_camera1;
  CameraGroupingResult previous;
};

TEST(MapMerger, FindsAndFusesDuplicatesAndCorrectsTheDrift) {
  TwoGroupMap m;
  internal::MapMerger merger(MapMergeOptions{});
  merger.Observe(m.s);
  const std::size_t points_before = m.s.points.size();
  const testing::PoseError before =
      testing::Compare(m.s.cameras[1].T_world_cam, m.truth_T_world_cam[1]);
  const std::vector<MapMergeReport> reports = merger.OnGroups(&m.s, m.previous);
  ASSERT_EQ(reports.size(), 1u);
  const MapMergeReport& r = reports[0];
  EXPECT_EQ(r.reference_cameras, std::vector<int>({0}));  // ties: the kept id
  EXPECT_EQ(r.moved_cameras, std::vector<int>({1}));
  ASSERT_TRUE(r.applied_correction) << r.reason;
  const testing::PoseError after =
      testing::Compare(m.s.cameras[1].T_world_cam, m.truth_T_world_cam[1]);
  // Points: every remaining point against its truth.
  double sq = 0.0;
  for (const auto& [id, p] : m.s.points)
    sq += (p.estimate.p_world - m.truth_of_point.at(id)).squaredNorm();
  const double point_rms = std::sqrt(sq / m.s.points.size());
  int camera1_on_reference = 0;  // camera 1's features of the shared structure now on camera 0's
  for (const auto& [track, rec] : m.s.cameras[1].tracks) {
    if (track <= 120 && rec.point != kInvalidPointId) {
      const auto& tracks0 = m.s.cameras[0].tracks;
      camera1_on_reference += tracks0.at(track).point == rec.point;
    }
  }
  std::printf(
      "candidates %d, inliers %d, fused %d (%d by proximity), moved %d points; camera 1 "
      "before %.3f m / %.2f deg, after %.4f m / %.3f deg; point RMS %.4f m; scale %.4f\n",
      r.num_candidates, r.num_inliers, r.num_fused, r.num_fused_proximity, r.num_moved_points,
      before.position_m, before.rotation_deg, after.position_m, after.rotation_deg, point_rms,
      r.correction_scale);
  EXPECT_GT(before.position_m, 0.3);
  EXPECT_LT(after.position_m, 0.03);
  EXPECT_LT(after.rotation_deg, 0.3);
  EXPECT_NEAR(r.correction_scale, 1.0 / 1.06, 0.01);
  EXPECT_LT(point_rms, 0.03);
  EXPECT_GE(r.num_fused, 114);  // of the 120 duplicates
  EXPECT_LE(r.num_fused, 120);
  EXPECT_EQ(points_before - m.s.points.size(), static_cast<std::size_t>(r.num_fused));
  EXPECT_EQ(camera1_on_reference, r.num_fused);
  EXPECT_EQ(r.num_moved_points, 180);  // camera 1's 120 copies and its 60 own points
}

// Two groups that mapped the same wall apart rarely chose the same corners: camera 1's group has
// mapped only a third of the features it shares with camera 0's map. The PnP of camera 1 against
// camera 0's map still uses them all; the scale and the fused pairs come from that third.
TEST(MapMerger, PlacesACameraWhoseGroupMappedOtherCorners) {
  TwoGroupMap m;
  int unmapped = 0;
  for (auto& [track, rec] : m.s.cameras[1].tracks) {
    if (track <= 120 && track % 3 != 0) {
      m.s.ErasePoint(rec.point);
      rec.point = kInvalidPointId;
      ++unmapped;
    }
  }
  ASSERT_EQ(unmapped, 80);
  internal::MapMerger merger(MapMergeOptions{});
  merger.Observe(m.s);
  const std::vector<MapMergeReport> reports = merger.OnGroups(&m.s, m.previous);
  ASSERT_EQ(reports.size(), 1u);
  const MapMergeReport& r = reports[0];
  ASSERT_TRUE(r.applied_correction) << r.reason;
  EXPECT_GE(r.num_inliers, 114);  // all 120 shared features, not only the 40 mapped
  EXPECT_LE(r.num_scale_pairs, 40);
  EXPECT_GE(r.num_scale_pairs, 36);
  const testing::PoseError after =
      testing::Compare(m.s.cameras[1].T_world_cam, m.truth_T_world_cam[1]);
  EXPECT_LT(after.position_m, 0.03);
  EXPECT_LT(after.rotation_deg, 0.3);
  EXPECT_NEAR(r.correction_scale, 1.0 / 1.06, 0.01);
}

TEST(MapMerger, WithoutMergingKeepsTheMapAndOptionsAreChecked) {
  TwoGroupMap m;
  MapMergeOptions o;
  o.merge_maps = false;
  internal::MapMerger merger(o);
  merger.Observe(m.s);
  const std::size_t points_before = m.s.points.size();
  EXPECT_TRUE(merger.OnGroups(&m.s, m.previous).empty());
  EXPECT_EQ(m.s.points.size(), points_before);
  // The evidence across groups: camera 0 and camera 1 in the previous groups.
  m.s.groups = m.previous;
  const internal::CrossGroupEvidence e = merger.Match(m.s, 0, 1);
  ASSERT_TRUE(e.ok) << e.reason;
  EXPECT_GE(e.num_inliers, 114);
  EXPECT_GE(e.pairs.size(), 114u);
  EXPECT_GT(e.area_ratio, 0.2);

  MapMergeOptions bad;
  bad.min_inliers = 3;
  EXPECT_THROW(internal::MapMerger{bad}, InvalidOptions);
}

}  // namespace
}  // namespace mavis::coslam
