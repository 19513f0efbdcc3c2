#include "mavis/coslam/co_slam_system.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "co_slam_synthetic_scene.h"
#include "mavis/base/errors.h"
#include "mavis/coslam/target_estimator.h"

namespace mavis::coslam {
namespace {

using testing::Compare;
using ::testing::HasSubstr;
using testing::PoseError;
using testing::SceneOptions;
using testing::SyntheticScene;

std::vector<std::optional<SE3d>> StartPoses(const SyntheticScene& scene, int num_cameras) {
  std::vector<std::optional<SE3d>> poses;
  for (int c = 0; c < num_cameras; ++c) poses.emplace_back(scene.T_world_cam(c, 0));
  return poses;
}

std::vector<CameraFeatures> AllFeatures(SyntheticScene* scene, int num_cameras, int frame) {
  std::vector<CameraFeatures> f;
  for (int c = 0; c < num_cameras; ++c) f.push_back(scene->Features(c, frame));
  return f;
}

std::unique_ptr<CoSlamSystem> MakeSystem(const SyntheticScene& scene, int num_cameras,
                                         bool known_start, const CoSlamOptions& options = {}) {
  std::vector<std::shared_ptr<const CameraModel>> cameras(num_cameras, scene.camera());
  auto system = std::make_unique<CoSlamSystem>(cameras, options);
  if (known_start) system->SetKnownStartPoses(StartPoses(scene, num_cameras));
  return system;
}

// Both ways of using the known start poses: the relative pose of the images aligned to them
// (default), and the known relative pose as it is.
TEST(CoSlamSystem, InitialisesMetricMapFromTwoOverlappingViews) {
  for (const bool trust : {false, true}) {
    SCOPED_TRACE(trust ? "known relative pose" : "essential matrix + alignment");
    SyntheticScene scene(SceneOptions{});
    CoSlamOptions options;
    options.init_trust_known_relative_pose = trust;
    auto system = MakeSystem(scene, 2, /*known_start=*/true, options);
    const CoSlamStep step = system->ProcessFeatures(scene.time(0), AllFeatures(&scene, 2, 0));
    ASSERT_TRUE(step.initialised) << step.reason;
    for (int c = 0; c < 2; ++c) {
      EXPECT_EQ(step.cameras[c].state, CameraState::kTracking);
      const PoseError e = Compare(step.cameras[c].T_world_cam, scene.T_world_cam(c, 0));
      std::printf("init (%s) camera %d: position error %.4f m, rotation error %.4f deg\n",
                  trust ? "known relative pose" : "essential", c, e.position_m, e.rotation_deg);
      EXPECT_LT(e.position_m, 0.02);
      EXPECT_LT(e.rotation_deg, 0.2);
    }
    // Map points against the scene (track id = point index + 1).
    std::vector<double> errors;
    for (const MapPointSummary& p : system->MapPoints()) {
      ASSERT_FALSE(p.tracks_now.empty());
      const int index = static_cast<int>(p.tracks_now.front().second) - 1;
      errors.push_back((p.p_world - scene.Point(index, 0)).norm());
    }
    ASSERT_GT(errors.size(), 100u);
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    std::printf("init: %zu points, median error %.4f m\n", errors.size(),
                errors[errors.size() / 2]);
    EXPECT_LT(errors[errors.size() / 2], 0.03);
  }
}

TEST(CoSlamSystem, InitialisesUpToScaleWithoutStartPoses) {
  SyntheticScene scene(SceneOptions{});
  auto system = MakeSystem(scene, 2, /*known_start=*/false);
  const CoSlamStep step = system->ProcessFeatures(scene.time(0), AllFeatures(&scene, 2, 0));
  ASSERT_TRUE(step.initialised) << step.reason;
  // Camera 0 is the map frame, the baseline has unit length.
  EXPECT_LT(step.cameras[0].T_world_cam.translation().norm(), 1e-6);
  const SE3d T_0_1 = step.cameras[1].T_world_cam;
  EXPECT_NEAR(T_0_1.translation().norm(), 1.0, 1e-5);  // the first pose update moves it
  const SE3d truth = scene.T_world_cam(0, 0).inverse() * scene.T_world_cam(1, 0);
  const double rotation_deg =
      (truth.rotation().inverse() * T_0_1.rotation()).Log().norm() * 180.0 / M_PI;
  const double direction_deg =
      std::acos(std::clamp(truth.translation().normalized().dot(T_0_1.translation()), -1.0, 1.0)) *
      180.0 / M_PI;
  std::printf("relative pose: rotation error %.4f deg, direction error %.4f deg\n", rotation_deg,
              direction_deg);
  EXPECT_LT(rotation_deg, 0.2);
  EXPECT_LT(direction_deg, 0.5);
}

CameraFeatures NoData() {
  CameraFeatures f;
  f.has_data = false;
  return f;
}

struct RunStats {
  std::vector<double> position_rms_m;
  std::vector<double> rotation_rms_deg;
  std::vector<int> tracked_frames;
  double mean_total_ms = 0.0;
};

RunStats RunScene(SyntheticScene* scene, CoSlamSystem* system, int num_cameras, int num_frames,
                  const std::function<void(int, const CoSlamStep&)>& per_step = {}) {
  RunStats stats;
  std::vector<double> sum_p(num_cameras, 0.0), sum_r(num_cameras, 0.0);
  stats.tracked_frames.assign(num_cameras, 0);
  double total_ms = 0.0;
  for (int k = 0; k < num_frames; ++k) {
    const CoSlamStep step =
        system->ProcessFeatures(scene->time(k), AllFeatures(scene, num_cameras, k));
    total_ms += step.timings.total_ms;
    for (int c = 0; c < num_cameras; ++c) {
      if (!step.cameras[c].pose_valid) continue;
      const PoseError e = Compare(step.cameras[c].T_world_cam, scene->T_world_cam(c, k));
      sum_p[c] += e.position_m * e.position_m;
      sum_r[c] += e.rotation_deg * e.rotation_deg;
      ++stats.tracked_frames[c];
    }
    if (per_step) per_step(k, step);
  }
  for (int c = 0; c < num_cameras; ++c) {
    const double n = std::max(1, stats.tracked_frames[c]);
    stats.position_rms_m.push_back(std::sqrt(sum_p[c] / n));
    stats.rotation_rms_deg.push_back(std::sqrt(sum_r[c] / n));
  }
  stats.mean_total_ms = total_ms / num_frames;
  return stats;
}

TEST(CoSlamSystem, TracksTwoMovingCamerasOverStaticScene) {
  SyntheticScene scene(SceneOptions{});
  auto system = MakeSystem(scene, 2, /*known_start=*/true);
  const int frames = 240;  // 8 s, each camera orbits about 55 degrees
  const RunStats stats = RunScene(&scene, system.get(), 2, frames);
  for (int c = 0; c < 2; ++c) {
    std::printf("camera %d: tracked %d/%d, position RMS %.4f m, rotation RMS %.4f deg\n", c,
                stats.tracked_frames[c], frames, stats.position_rms_m[c],
                stats.rotation_rms_deg[c]);
    EXPECT_EQ(stats.tracked_frames[c], frames);
    EXPECT_LT(stats.position_rms_m[c], 0.015);  // measured 0.0022 m at seed 3
    EXPECT_LT(stats.rotation_rms_deg[c], 0.1);  // measured 0.017 deg
  }
  std::printf("mean step time %.2f ms\n", stats.mean_total_ms);
}

TEST(CoSlamSystem, ClassifiesPointsOnMovingTargetAsDynamic) {
  SceneOptions so;
  so.num_target = 120;
  SyntheticScene scene(so);
  CoSlamOptions options;
  options.target.min_points = 8;
  auto system = MakeSystem(scene, 2, /*known_start=*/true, options);
  const int frames = 300;
  // Over the last 150 steps: of the target points (both cameras see all of them: no occlusion)
  // how many are mapped dynamic; of the static scene points in the map, how many are called
  // dynamic; the dynamic points' and the target's position errors.
  long target_seen = 0, target_dynamic = 0, static_mapped = 0, static_dynamic = 0;
  long num_dynamic_points = 0, wrong_dynamic = 0;
  double target_sq = 0.0, point_sq = 0.0, medoid_sq = 0.0, velocity_sq = 0.0;
  int target_steps = 0;
  const RunStats stats =
      RunScene(&scene, system.get(), 2, frames, [&](int k, const CoSlamStep& step) {
        if (k < frames / 2) return;
        std::map<PointId, int> scene_index;
        for (const MapPointSummary& p : system->MapPoints()) {
          if (p.tracks_now.empty()) continue;
          const int index = static_cast<int>(p.tracks_now.front().second) - 1;
          scene_index[p.id] = index;
          if (scene.is_target(index)) {
            target_dynamic += p.state == MapPointState::kDynamic && p.tracks_now.size() >= 2;
          } else {
            ++static_mapped;
            static_dynamic += p.state == MapPointState::kDynamic;
          }
        }
        target_seen += so.num_target;
        std::vector<Eigen::Vector3d> truth;
        for (const DynamicPoint& d : step.dynamic_points) {
          const int index = scene_index.at(d.id);
          truth.push_back(scene.Point(index, k));
          point_sq += (d.p_world - truth.back()).squaredNorm();
          ++num_dynamic_points;
          wrong_dynamic += !scene.is_target(index);
        }
        if (step.target.valid && !truth.empty()) {
          target_sq += (step.target.p_world - scene.TargetCentre(k)).squaredNorm();
          double nearest = std::numeric_limits<double>::infinity();
          for (const Eigen::Vector3d& t : truth) {
            nearest = std::min(nearest, (step.target.p_medoid_world - t).norm());
          }
          medoid_sq += nearest * nearest;
          const Eigen::Vector3d v_truth =
              (scene.TargetCentre(k + 1) - scene.TargetCentre(k - 1)) / (2.0 / 30.0);
          velocity_sq += (step.target.v_world - v_truth).squaredNorm();
          ++target_steps;
        }
      });
  const double recall = static_cast<double>(target_dynamic) / target_seen;
  const double false_rate = static_cast<double>(static_dynamic) / std::max(1L, static_mapped);
  const double target_rms = std::sqrt(target_sq / std::max(1, target_steps));
  const double medoid_rms = std::sqrt(medoid_sq / std::max(1, target_steps));
  const double velocity_rms = std::sqrt(velocity_sq / std::max(1, target_steps));
  const double point_rms = std::sqrt(point_sq / std::max(1L, num_dynamic_points));
  std::printf("target points mapped dynamic: %.3f (%ld of %ld)\n", recall, target_dynamic,
              target_seen);
  std::printf("static points called dynamic: %.4f (%ld of %ld)\n", false_rate, static_dynamic,
              static_mapped);
  std::printf("dynamic points output: %ld, %ld not on the target, position RMS %.4f m\n",
              num_dynamic_points, wrong_dynamic, point_rms);
  std::printf(
      "target on %d of %d steps: RMS %.3f m to the centre, medoid to its true point "
      "%.4f m, velocity RMS %.3f m/s\n",
      target_steps, frames / 2, target_rms, medoid_rms, velocity_rms);
  for (int c = 0; c < 2; ++c) {
    std::printf("camera %d: position RMS %.4f m, rotation RMS %.4f deg\n", c,
                stats.position_rms_m[c], stats.rotation_rms_deg[c]);
    EXPECT_EQ(stats.tracked_frames[c], frames);
    EXPECT_LT(stats.position_rms_m[c], 0.03);
  }
  EXPECT_GT(recall, 0.5);
  EXPECT_LT(false_rate, 0.02);
  EXPECT_LE(wrong_dynamic, num_dynamic_points / 100);
  EXPECT_LT(point_rms, 0.05);
  EXPECT_GT(target_steps, frames / 2 * 8 / 10);
  // The medoid is one of the points, which lie on the cube's faces, 0.3 m or more from the
  // centre: against the centre that bias dominates; against the true position of the point it
  // chose the estimation error shows.
  EXPECT_LT(target_rms, 0.45);
  EXPECT_LT(medoid_rms, 0.05);
  EXPECT_LT(velocity_rms, 0.35);  // measured 0.24 m/s: the medoid jumps between points
}

TEST(CoSlamSystem, ReportsCameraWithoutDataAndKeepsTrackingTheOther) {
  SyntheticScene scene(SceneOptions{});
  auto system = MakeSystem(scene, 2, /*known_start=*/true);
  const int frames = 150, stop = 60;
  double last_error_m = 1.0;
  for (int k = 0; k < frames; ++k) {
    std::vector<CameraFeatures> f = AllFeatures(&scene, 2, k);
    if (k >= stop) f[1] = NoData();
    const CoSlamStep step = system->ProcessFeatures(scene.time(k), f);
    if (k >= stop) {
      EXPECT_EQ(step.cameras[1].state, CameraState::kLost) << k;
      EXPECT_FALSE(step.cameras[1].pose_valid);
      EXPECT_THAT(step.cameras[1].reason, HasSubstr("no data"));
      EXPECT_EQ(step.cameras[1].health.frames_without_data, k - stop + 1);
    }
    ASSERT_EQ(step.cameras[0].state, CameraState::kTracking) << k;
    ASSERT_TRUE(step.cameras[0].pose_valid) << k;
    last_error_m = Compare(step.cameras[0].T_world_cam, scene.T_world_cam(0, k)).position_m;
  }
  std::printf("camera 0 alone for %d steps: final position error %.4f m\n", frames - stop,
              last_error_m);
  EXPECT_LT(last_error_m, 0.05);
}

TEST(CoSlamSystem, LostCameraRegistersAgainWhenDataReturns) {
  SyntheticScene scene(SceneOptions{});
  auto system = MakeSystem(scene, 2, /*known_start=*/true);
  CoSlamStep step;
  for (int k = 0; k < 120; ++k) {
    std::vector<CameraFeatures> f = AllFeatures(&scene, 2, k);
    if (k >= 40 && k < 80) f[1] = NoData();
    step = system->ProcessFeatures(scene.time(k), f);
  }
  EXPECT_EQ(step.cameras[1].state, CameraState::kTracking) << step.cameras[1].reason;
  EXPECT_LT(Compare(step.cameras[1].T_world_cam, scene.T_world_cam(1, 119)).position_m, 0.05);
}

// Registration against the map made impossible (register_min_inliers above any match count): a
// lost camera can only come back by being placed from the camera that tracks, through their
// essential matrix scaled by that camera's mapped points; without the placement it stays lost.
TEST(CoSlamSystem, LostCameraTheMapCannotRegisterIsPlacedFromTheOther) {
  for (const bool place : {true, false}) {
    SyntheticScene scene(SceneOptions{});
    CoSlamOptions o;
    o.register_min_inliers = 100000;
    o.place_min_scale_points = place ? 6 : 0;
    auto system = MakeSystem(scene, 2, /*known_start=*/true, o);
    CoSlamStep step;
    int placed_at = -1;
    for (int k = 0; k < 120; ++k) {
      std::vector<CameraFeatures> f = AllFeatures(&scene, 2, k);
      if (k >= 40 && k < 50) f[1] = NoData();
      step = system->ProcessFeatures(scene.time(k), f);
      if (step.cameras[1].health.placed_from == 0 && placed_at < 0) placed_at = k;
      ASSERT_TRUE(step.cameras[0].pose_valid) << k;
    }
    if (!place) {
      EXPECT_EQ(placed_at, -1);
      EXPECT_EQ(step.cameras[1].state, CameraState::kLost);
      continue;
    }
    EXPECT_EQ(placed_at, 50);  // the first step with data again
    EXPECT_EQ(step.cameras[1].state, CameraState::kTracking) << step.cameras[1].reason;
    EXPECT_EQ(step.cameras[1].group_id, step.cameras[0].group_id);
    const double error_m =
        Compare(step.cameras[1].T_world_cam, scene.T_world_cam(1, 119)).position_m;
    std::printf("camera 1 placed from camera 0 at step %d: position error at step 119 %.4f m\n",
                placed_at, error_m);
    EXPECT_LT(error_m, 0.05);
  }
}

TEST(CoSlamSystem, ThirdCameraRegistersAgainstTheSharedMapAndTracks) {
  SceneOptions so;
  so.camera_separation_rad = 0.4;
  SyntheticScene scene(so, /*num_cameras=*/3);
  auto system = MakeSystem(scene, 3, /*known_start=*/true);
  const int frames = 120;
  const RunStats stats = RunScene(&scene, system.get(), 3, frames);
  for (int c = 0; c < 3; ++c) {
    std::printf("camera %d of 3: tracked %d/%d, position RMS %.4f m, rotation RMS %.4f deg\n", c,
                stats.tracked_frames[c], frames, stats.position_rms_m[c],
                stats.rotation_rms_deg[c]);
    EXPECT_GE(stats.tracked_frames[c], frames - 1);  // the third may register one step late
    EXPECT_LT(stats.position_rms_m[c], 0.015);
  }
}

TEST(CoSlamSystem, InterCameraPoseOverDynamicPointsKeepsPosesAccurate) {
  SceneOptions so;
  so.num_target = 120;
  SyntheticScene scene(so);
  CoSlamOptions options;
  options.inter_camera_min_static = 100000;  // always: the joint estimate runs every step
  auto system = MakeSystem(scene, 2, /*known_start=*/true, options);
  int joint_steps = 0;
  const int frames = 200;
  const RunStats stats =
      RunScene(&scene, system.get(), 2, frames, [&](int, const CoSlamStep& step) {
        joint_steps += step.cameras[0].health.inter_camera_pose;
      });
  std::printf("joint inter-camera pose on %d of %d steps; position RMS %.4f / %.4f m\n",
              joint_steps, frames, stats.position_rms_m[0], stats.position_rms_m[1]);
  EXPECT_GT(joint_steps, frames / 2);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(stats.tracked_frames[c], frames);
    EXPECT_LT(stats.position_rms_m[c], 0.03);
  }
}

TEST(CoSlamSystem, RejectsBadInput) {
  SyntheticScene scene(SceneOptions{});
  auto system = MakeSystem(scene, 2, /*known_start=*/false);
  std::vector<CameraFeatures> one = {scene.Features(0, 0)};
  EXPECT_THAT([&] { system->ProcessFeatures(scene.time(0), one); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("1 feature sets for 2 cameras")));
  std::vector<CameraFeatures> f = AllFeatures(&scene, 2, 0);
  f[1].uv_px.pop_back();
  EXPECT_THAT([&] { system->ProcessFeatures(scene.time(0), f); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("camera 1")));
  system->ProcessFeatures(scene.time(1), AllFeatures(&scene, 2, 1));
  EXPECT_THAT([&] { system->ProcessFeatures(scene.time(1), AllFeatures(&scene, 2, 1)); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("not after")));
  const std::vector<cv::Mat> images = {cv::Mat(480, 640, CV_8UC3), cv::Mat(480, 640, CV_8UC1)};
  EXPECT_THAT([&] { system->ProcessImages(scene.time(2), images); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("8-bit grey")));
  std::vector<std::shared_ptr<const CameraModel>> five(5, scene.camera());
  EXPECT_THROW(CoSlamSystem(five, CoSlamOptions{}), InvalidOptions);
}

}  // namespace
}  // namespace mavis::coslam
