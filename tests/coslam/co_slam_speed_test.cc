// The background bundle adjustment of CoSlamSystem (ba_in_background): runs with the same input
// give the same result, it tracks as well as the synchronous solve, a system destroyed with a
// solve in flight waits for it, and its options are checked.

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "co_slam_synthetic_scene.h"
#include "mavis/base/errors.h"
#include "mavis/coslam/co_slam_system.h"

namespace mavis::coslam {
namespace {

using testing::Compare;
using testing::PoseError;
using testing::SceneOptions;
using testing::SyntheticScene;

struct SceneRun {
  std::vector<std::vector<std::optional<SE3d>>> poses;  // per step, per camera
  std::vector<double> position_rms_m;
  int ba_reports = 0;  // steps reporting an applied bundle adjustment
  int tracked = 0;     // camera-steps with a pose
};

SceneRun RunScene(const CoSlamOptions& options, int num_frames, std::uint64_t scene_seed = 3) {
  SceneOptions so;
  so.seed = scene_seed;
  SyntheticScene scene(so);
  std::vector<std::shared_ptr<const CameraModel>> cameras(2, scene.camera());
  CoSlamSystem system(cameras, options);
  system.SetKnownStartPoses(
      std::vector<std::optional<SE3d>>{scene.T_world_cam(0, 0), scene.T_world_cam(1, 0)});
  SceneRun run;
  std::vector<double> sum(2, 0.0);
  std::vector<int> n(2, 0);
  for (int k = 0; k < num_frames; ++k) {
    std::vector<CameraFeatures> f = {scene.Features(0, k), scene.Features(1, k)};
    const CoSlamStep step = system.ProcessFeatures(scene.time(k), f);
    run.ba_reports += step.ba_ran ? 1 : 0;
    std::vector<std::optional<SE3d>> poses;
    for (int c = 0; c < 2; ++c) {
      if (!step.cameras[c].pose_valid) {
        poses.emplace_back();
        continue;
      }
      poses.emplace_back(step.cameras[c].T_world_cam);
      const PoseError e = Compare(step.cameras[c].T_world_cam, scene.T_world_cam(c, k));
      sum[c] += e.position_m * e.position_m;
      ++n[c];
      ++run.tracked;
    }
    run.poses.push_back(std::move(poses));
  }
  for (int c = 0; c < 2; ++c) run.position_rms_m.push_back(std::sqrt(sum[c] / std::max(1, n[c])));
  return run;
}

CoSlamOptions Background(int apply_after_frames = 5) {
  CoSlamOptions o;
  o.ba_in_background = true;
  o.ba_apply_after_frames = apply_after_frames;
  return o;
}

CoSlamOptions Synchronous() {
  CoSlamOptions o;
  o.ba_in_background = false;
  return o;
}

TEST(CoSlamBackgroundBundle, SameInputGivesIdenticalPoses) {
  const int frames = 150;
  const SceneRun a = RunScene(Background(), frames);
  const SceneRun b = RunScene(Background(), frames);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  int compared = 0;
  for (std::size_t k = 0; k < a.poses.size(); ++k) {
    for (int c = 0; c < 2; ++c) {
      ASSERT_EQ(a.poses[k][c].has_value(), b.poses[k][c].has_value()) << "step " << k;
      if (!a.poses[k][c]) continue;
      // Bit for bit: the correction arrives at a fixed step whatever the solver's speed.
      EXPECT_EQ(a.poses[k][c]->matrix(), b.poses[k][c]->matrix()) << "step " << k;
      ++compared;
    }
  }
  EXPECT_GT(compared, 2 * frames - 10);
  // A solve every 10 steps from step 10; each is reported by the next call after it applied.
  EXPECT_GE(a.ba_reports, frames / 10 - 2);
  EXPECT_EQ(a.ba_reports, b.ba_reports);
}

TEST(CoSlamBackgroundBundle, TracksAsWellAsTheSynchronousSolve) {
  const int frames = 240;
  const SceneRun sync = RunScene(Synchronous(), frames);
  const SceneRun background = RunScene(Background(), frames);
  const SceneRun late = RunScene(Background(/*apply_after_frames=*/10), frames);
  for (int c = 0; c < 2; ++c) {
    std::printf(
        "camera %d: position RMS synchronous %.4f m, background %.4f m (applied after 5 "
        "steps), %.4f m (after 10)\n",
        c, sync.position_rms_m[c], background.position_rms_m[c], late.position_rms_m[c]);
    EXPECT_LT(sync.position_rms_m[c], 0.015);
    EXPECT_LT(background.position_rms_m[c], 0.015);
    EXPECT_LT(late.position_rms_m[c], 0.015);
    // Not much worse than the synchronous solve: the correction is a few steps late.
    EXPECT_LT(background.position_rms_m[c], 1.5 * sync.position_rms_m[c] + 0.002);
  }
  EXPECT_EQ(background.tracked, 2 * frames);
  EXPECT_EQ(late.tracked, 2 * frames);
  // The runs differ (the solve is applied later), so the background path really ran.
  bool differs = false;
  for (std::size_t k = 0; k < sync.poses.size() && !differs; ++k) {
    for (int c = 0; c < 2; ++c) {
      if (sync.poses[k][c] && background.poses[k][c] &&
          sync.poses[k][c]->matrix() != background.poses[k][c]->matrix()) {
        differs = true;
      }
    }
  }
  EXPECT_TRUE(differs);
}

TEST(CoSlamBackgroundBundle, DestroyedWithASolveInFlight) {
  SyntheticScene scene(SceneOptions{});
  std::vector<std::shared_ptr<const CameraModel>> cameras(2, scene.camera());
  for (int stop : {10, 11, 14}) {
    auto system = std::make_unique<CoSlamSystem>(cameras, Background());
    system->SetKnownStartPoses(
        std::vector<std::optional<SE3d>>{scene.T_world_cam(0, 0), scene.T_world_cam(1, 0)});
    CoSlamStep step;
    for (int k = 0; k <= stop; ++k) {
      const std::vector<CameraFeatures> f = {scene.Features(0, k), scene.Features(1, k)};
      step = system->ProcessFeatures(scene.time(k), f);
    }
    EXPECT_TRUE(step.cameras[0].pose_valid);
    system.reset();  // the solve started at step 10 is waited for, not left running
  }
}

TEST(CoSlamBackgroundBundle, OptionsAreChecked) {
  CoSlamOptions o = Background();
  o.ba_apply_after_frames = 0;
  EXPECT_THROW(o.Check(), InvalidOptions);
  o.ba_apply_after_frames = o.ba_interval + 1;
  EXPECT_THROW(o.Check(), InvalidOptions);
  o.ba_apply_after_frames = o.ba_interval;
  EXPECT_NO_THROW(o.Check());
  o.ba_interval = 0;  // no bundle adjustment: the delay does not matter
  o.ba_apply_after_frames = 50;
  EXPECT_NO_THROW(o.Check());
}

}  // namespace
}  // namespace mavis::coslam
