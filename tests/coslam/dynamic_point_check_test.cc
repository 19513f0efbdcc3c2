// CheckDynamicTrack on synthetic tracks: two cameras side by side moving along x, looking along
// +z, observe a static point, a point moving out of the epipolar planes and one moving inside
// them.

#include "mavis/coslam/dynamic_point_check.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/geometry/so3.h"

namespace mavis::coslam {
namespace {

class DynamicPointCheckTest : public ::testing::Test {
 protected:
  DynamicPointCheckTest()
      : camera_(Eigen::Vector4d(500.0, 500.0, 319.5, 239.5), 640, 480),
        cameras_{&camera_, &camera_} {}

  // Camera c at frame k: 0.4 m apart, both moving 0.05 m/frame along x with a slow yaw.
  SE3d Pose(int c, int k) const {
    const Eigen::Vector3d t(0.05 * k + 0.4 * c, 0.02 * c, 0.01 * k);
    return SE3d(SO3d::RotY(0.01 * k - 0.05 * c), t);
  }

  // Observes p_world(k) in every camera for frames [first, last]; noise_px 0 = exact.
  std::vector<TrackObservation> Track(const auto& p_world, int first, int last,
                                      double noise_px = 0.0, std::uint64_t seed = 1) const {
    Rng rng(seed);
    std::vector<TrackObservation> track;
    for (int k = first; k <= last; ++k) {
      for (int c = 0; c < 2; ++c) {
        TrackObservation o;
        o.camera_index = c;
        o.frame = k;
        o.T_world_cam = Pose(c, k);
        const bool ok = camera_.Project(o.T_world_cam.inverse() * p_world(k), &o.uv);
        EXPECT_TRUE(ok);
        o.uv += noise_px * Eigen::Vector2d(rng.Gaussian(), rng.Gaussian());
        track.push_back(o);
      }
    }
    return track;
  }

  PinholeCamera camera_;
  std::vector<const CameraModel*> cameras_;
  DynamicPointCheckOptions options_;
};

TEST_F(DynamicPointCheckTest, StaticPointSatisfiesEveryEpipolarConstraint) {
  const auto still = [](int) { return Eigen::Vector3d(0.5, 0.2, 4.0); };
  const DynamicCheckResult r = CheckDynamicTrack(Track(still, 0, 9), cameras_, options_);
  EXPECT_EQ(r.verdict, DynamicCheckVerdict::kStatic);
  EXPECT_EQ(r.num_frames, 10);
  EXPECT_EQ(r.num_tested, 18);  // 9 past frames x 2 cameras
  EXPECT_EQ(r.num_outliers, 0);
  EXPECT_LT(r.max_error_px, 1e-6);
}

TEST_F(DynamicPointCheckTest, StaticPointWithPixelNoiseStaysStatic) {
  const auto still = [](int) { return Eigen::Vector3d(-0.3, 0.4, 5.0); };
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const DynamicCheckResult r =
        CheckDynamicTrack(Track(still, 0, 19, /*noise_px=*/1.0, seed), cameras_, options_);
    EXPECT_EQ(r.verdict, DynamicCheckVerdict::kStatic) << seed;
    EXPECT_LT(r.max_error_px, options_.max_epipolar_error_px) << seed;
  }
}

TEST_F(DynamicPointCheckTest, PointMovingOutOfTheEpipolarPlanesIsDynamic) {
  // Baselines are (mostly) along x, so vertical motion leaves the epipolar planes.
  const auto rising = [](int k) { return Eigen::Vector3d(0.5, 0.2 - 0.04 * k, 4.0); };
  const DynamicCheckResult r = CheckDynamicTrack(Track(rising, 0, 9, 1.0), cameras_, options_);
  EXPECT_EQ(r.verdict, DynamicCheckVerdict::kDynamic);
  EXPECT_GT(r.num_outliers, options_.outlier_count_threshold);
  EXPECT_GT(r.max_error_px, 20.0);
}

TEST_F(DynamicPointCheckTest, SlowMotionIsDynamicNormallyButNotWithTheAfterMergeThreshold) {
  const auto creeping = [](int k) { return Eigen::Vector3d(0.5, 0.2 - 0.006 * k, 4.0); };
  const std::vector<TrackObservation> track = Track(creeping, 0, 19);
  const DynamicCheckResult normal = CheckDynamicTrack(track, cameras_, options_);
  const DynamicCheckResult merged = CheckDynamicTrack(track, cameras_, options_, true);
  EXPECT_EQ(normal.verdict, DynamicCheckVerdict::kDynamic) << normal.max_error_px;
  EXPECT_EQ(merged.verdict, DynamicCheckVerdict::kStatic) << merged.max_error_px;
}

TEST_F(DynamicPointCheckTest, OnlyTheRecentWindowCounts) {
  // Moving in frames 0-9, still afterwards: at frame 40 the window (21-40) holds only still
  // observations. The same track judged at frame 12 is dynamic.
  const auto moving_then_still = [](int k) {
    return Eigen::Vector3d(0.5, 0.2 - 0.04 * std::min(k, 10), 4.0);
  };
  EXPECT_EQ(CheckDynamicTrack(Track(moving_then_still, 0, 40), cameras_, options_).verdict,
            DynamicCheckVerdict::kStatic);
  EXPECT_EQ(CheckDynamicTrack(Track(moving_then_still, 0, 12), cameras_, options_).verdict,
            DynamicCheckVerdict::kDynamic);
}

TEST_F(DynamicPointCheckTest, ShortTracksAndSameInstantPairsAreNotJudged) {
  const auto rising = [](int k) { return Eigen::Vector3d(0.5, 0.2 - 0.04 * k, 4.0); };
  const DynamicCheckResult short_track = CheckDynamicTrack(Track(rising, 0, 3), cameras_, options_);
  EXPECT_EQ(short_track.verdict, DynamicCheckVerdict::kTooShort);
  EXPECT_EQ(short_track.num_frames, 4);
  // One frame from two cameras: a moving point is still one point at one instant.
  options_.min_frames = 2;
  const DynamicCheckResult one_frame = CheckDynamicTrack(Track(rising, 5, 5), cameras_, options_);
  EXPECT_EQ(one_frame.verdict, DynamicCheckVerdict::kTooShort);
  EXPECT_EQ(CheckDynamicTrack({}, cameras_, options_).verdict, DynamicCheckVerdict::kTooShort);
}

TEST_F(DynamicPointCheckTest, NoBaselineGivesNoEvidence) {
  TrackObservation a, b;
  a.uv = {100.0, 100.0};
  b.uv = {300.0, 200.0};  // any pixels: a pure rotation has no epipolar geometry
  b.T_world_cam = SE3d(SO3d::RotY(0.1), Eigen::Vector3d::Zero());
  EXPECT_LT(EpipolarDistancePx(camera_, a, camera_, b), 0.0);
}

TEST_F(DynamicPointCheckTest, BadCameraIndexOrPixelIsAnInputError) {
  const auto still = [](int) { return Eigen::Vector3d(0.5, 0.2, 4.0); };
  std::vector<TrackObservation> track = Track(still, 0, 9);
  track[3].camera_index = 7;
  EXPECT_THROW(CheckDynamicTrack(track, cameras_, options_), InputError);
  track = Track(still, 0, 9);
  track[2].uv.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CheckDynamicTrack(track, cameras_, options_), InputError);
  options_.min_frames = 50;  // above max_frames
  EXPECT_THROW(CheckDynamicTrack(Track(still, 0, 9), cameras_, options_), InvalidOptions);
}

}  // namespace
}  // namespace mavis::coslam
