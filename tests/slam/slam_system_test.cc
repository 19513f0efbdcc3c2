#include "mavis/slam/slam_system.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <numbers>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/umeyama.h"
#include "synthetic_room.h"

namespace mavis::slam {
namespace {

using ::testing::HasSubstr;
using testing::PoseSample;
using testing::SyntheticRoom;
using ::testing::ThrowsMessage;

std::shared_ptr<const PinholeCamera> MakeCamera(int width = 480, int height = 360) {
  const double f = 0.75 * width;
  return std::make_shared<PinholeCamera>(
      Eigen::Vector4d(f, f, (width - 1) / 2.0, (height - 1) / 2.0), width, height);
}

SlamOptions SingleThread() {
  SlamOptions o;
  o.mapping_thread = false;
  return o;
}

const SyntheticRoom& Room() {
  static const SyntheticRoom room(/*seed=*/5);
  return room;
}

// CPU time of the calling thread: the per-frame cost without the other processes of a busy
// machine (wall-clock stage timings are in FrameResult).
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct SlamRun {
  double render_ms = 0.0;
  std::vector<double> cpu_ms;  // per frame, tracking thread
  std::vector<FrameResult> results;
  std::vector<PoseSample> truth;
};

SlamRun RunSlam(SlamSystem* slam, const PinholeCamera& camera, const std::vector<PoseSample>& traj,
                const std::function<bool(int)>& blank = {}) {
  SlamRun run;
  run.truth = traj;
  for (int i = 0; i < static_cast<int>(traj.size()); ++i) {
    const auto start = std::chrono::steady_clock::now();
    cv::Mat image = Room().Render(camera, traj[i].T_world_cam);
    run.render_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (blank && blank(i)) image.setTo(0);
    const double cpu_start = ThreadCpuMs();
    run.results.push_back(slam->ProcessFrame(traj[i].t_ns, image));
    run.cpu_ms.push_back(ThreadCpuMs() - cpu_start);
  }
  slam->Flush();
  return run;
}

struct Accuracy {
  int num_poses = 0;
  double ate_rmse_m = 0.0;
  double path_length_m = 0.0;
  Sim3d S_world_map;
};

Accuracy Evaluate(const SlamRun& run) {
  std::vector<Eigen::Vector3d> est, truth;
  Accuracy acc;
  for (size_t i = 0; i < run.results.size(); ++i) {
    if (i > 0) {
      acc.path_length_m +=
          (run.truth[i].T_world_cam.translation() - run.truth[i - 1].T_world_cam.translation())
              .norm();
    }
    if (!run.results[i].pose_valid) continue;
    est.push_back(run.results[i].T_map_cam.translation());
    truth.push_back(run.truth[i].T_world_cam.translation());
  }
  acc.num_poses = static_cast<int>(est.size());
  const UmeyamaResult align = AlignUmeyama(est, truth, /*with_scale=*/true);
  if (!align.ok) return acc;
  acc.S_world_map = align.S_target_source;
  double sum = 0.0;
  for (size_t i = 0; i < est.size(); ++i) {
    sum += (acc.S_world_map * est[i] - truth[i]).squaredNorm();
  }
  acc.ate_rmse_m = std::sqrt(sum / est.size());
  return acc;
}

int FirstFrameIn(const SlamRun& run, TrackingState state, int from = 0) {
  for (int i = from; i < static_cast<int>(run.results.size()); ++i) {
    if (run.results[i].state == state) return i;
  }
  return -1;
}

double MedianCpuMs(const SlamRun& run, int from) {
  std::vector<double> ms;
  for (size_t i = from; i < run.results.size(); ++i) {
    if (run.results[i].state == TrackingState::kTracking && !run.results[i].is_keyframe) {
      ms.push_back(run.cpu_ms[i]);
    }
  }
  if (ms.empty()) return 0.0;
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

// Median of one stage over the tracked frames that made no keyframe.
double MedianMs(const SlamRun& run, int from, double StageTimings::*stage) {
  std::vector<double> ms;
  for (size_t i = from; i < run.results.size(); ++i) {
    if (run.results[i].state == TrackingState::kTracking && !run.results[i].is_keyframe) {
      ms.push_back(run.results[i].timings.*stage);
    }
  }
  if (ms.empty()) return 0.0;
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

TEST(SlamSystem, RejectsBadInput) {
  const auto camera = MakeCamera(160, 120);
  SlamSystem slam(camera, SingleThread());
  EXPECT_THAT([&] { slam.ProcessFrame(1, cv::Mat()); },
              ThrowsMessage<InputError>(HasSubstr("empty image")));
  EXPECT_THAT([&] { slam.ProcessFrame(1, cv::Mat(100, 160, CV_8UC1, cv::Scalar(0))); },
              ThrowsMessage<InputError>(HasSubstr("image is 160x100, the camera is 160x120")));
  EXPECT_THAT([&] { slam.ProcessFrame(1, cv::Mat(120, 160, CV_8UC3, cv::Scalar(0))); },
              ThrowsMessage<InputError>(HasSubstr("8-bit grey")));
  EXPECT_THAT([&] { slam.ProcessFrame(1, cv::Mat(120, 160, CV_32F, cv::Scalar(0))); },
              ThrowsMessage<InputError>(HasSubstr("8-bit grey")));
  const cv::Mat grey(120, 160, CV_8UC1, cv::Scalar(0));
  EXPECT_NO_THROW(slam.ProcessFrame(100, grey));
  EXPECT_THAT([&] { slam.ProcessFrame(100, grey); },
              ThrowsMessage<InputError>(HasSubstr("not after the previous frame")));
  EXPECT_THAT([&] { slam.ProcessFrame(50, grey); },
              ThrowsMessage<InputError>(HasSubstr("not after the previous frame")));
}

TEST(SlamSystem, BlankImagesSayWhyTheyWait) {
  const auto camera = MakeCamera(160, 120);
  SlamSystem slam(camera, SingleThread());
  const FrameResult r = slam.ProcessFrame(1, cv::Mat(120, 160, CV_8UC1, cv::Scalar(128)));
  EXPECT_EQ(r.state, TrackingState::kInitialising);
  EXPECT_FALSE(r.pose_valid);
  EXPECT_THAT(r.reason, HasSubstr("corners"));
}

TEST(SlamSystem, WaitsWithReasonWithoutMotion) {
  const auto camera = MakeCamera(320, 240);
  SlamSystem slam(camera, SingleThread());
  std::vector<PoseSample> traj;
  for (int i = 0; i < 30; ++i) {
    traj.push_back({1'000'000'000 + i * 50'000'000LL, testing::ForwardCamera({-1, 0, 1.4}, 0.1)});
  }
  const SlamRun run = RunSlam(&slam, *camera, traj);
  for (const FrameResult& r : run.results) {
    EXPECT_EQ(r.state, TrackingState::kInitialising);
    EXPECT_FALSE(r.reason.empty());
  }
  EXPECT_THAT(run.results.back().reason, HasSubstr("motion"));
  std::printf("static: render %.1f ms/frame, slam %.1f ms/frame\n", run.render_ms / 30,
              run.results.back().timings.total_ms);
  EXPECT_TRUE(slam.Keyframes().empty());
}

TEST(SlamSystem, WaitsWithReasonOnPureRotation) {
  const auto camera = MakeCamera(320, 240);
  SlamSystem slam(camera, SingleThread());
  std::vector<PoseSample> traj;
  for (int i = 0; i < 50; ++i) {
    const double yaw = 0.4 * std::sin(i * 0.06);  // up to 23 deg, no translation
    traj.push_back({1'000'000'000 + i * 50'000'000LL, testing::ForwardCamera({-1, 0, 1.4}, yaw)});
  }
  const SlamRun run = RunSlam(&slam, *camera, traj);
  int parallax_reasons = 0;
  for (const FrameResult& r : run.results) {
    EXPECT_EQ(r.state, TrackingState::kInitialising) << r.reason;
    EXPECT_FALSE(r.reason.empty());
    parallax_reasons += r.reason.find("parallax") != std::string::npos ? 1 : 0;
  }
  EXPECT_GT(parallax_reasons, 10);
  std::printf("pure rotation, last reason: %s\n", run.results.back().reason.c_str());
}

TEST(SlamSystem, InitialisesQuicklyAndTracksASweep) {
  // MAVIS_SLAM_SWEEP_752=1 runs it at 752x480 (EuRoC size) for the per-frame cost.
  const bool full_size = std::getenv("MAVIS_SLAM_SWEEP_752") != nullptr;
  const auto camera = full_size ? MakeCamera(752, 480) : MakeCamera();
  SlamSystem slam(camera, SingleThread());
  const SlamRun run = RunSlam(&slam, *camera, testing::SweepTrajectory(10.0));
  const int init = FirstFrameIn(run, TrackingState::kTracking);
  ASSERT_GE(init, 0) << run.results.back().reason;
  EXPECT_LE(init, 30) << "initialisation took more than 1.5 s of motion";
  for (int i = init; i < static_cast<int>(run.results.size()); ++i) {
    EXPECT_TRUE(run.results[i].pose_valid) << "frame " << i << ": " << run.results[i].reason;
  }
  const Accuracy acc = Evaluate(run);
  std::printf(
      "sweep: init at frame %d, %d poses, ATE %.4f m over %.2f m (%.2f %%), %zu "
      "keyframes, %zu points, median frame %.2f ms (klt %.2f, pose %.2f, keyframe %.2f)\n",
      init, acc.num_poses, acc.ate_rmse_m, acc.path_length_m,
      100 * acc.ate_rmse_m / acc.path_length_m, slam.Keyframes().size(), slam.MapPoints().size(),
      MedianMs(run, init, &StageTimings::total_ms), MedianMs(run, init, &StageTimings::klt_ms),
      MedianMs(run, init, &StageTimings::pose_ms), MedianMs(run, init, &StageTimings::keyframe_ms));
  std::printf("sweep: median CPU per tracked frame %.2f ms at %dx%d\n", MedianCpuMs(run, init),
              camera->width(), camera->height());
  EXPECT_LT(acc.ate_rmse_m, 0.01 * acc.path_length_m);
  EXPECT_GE(slam.Keyframes().size(), 5u);
}

TEST(SlamSystem, SingleThreadModeIsDeterministic) {
  const auto camera = MakeCamera(320, 240);
  const auto traj = testing::SweepTrajectory(4.0);
  std::vector<SlamRun> runs;
  for (int k = 0; k < 2; ++k) {
    SlamSystem slam(camera, SingleThread());
    runs.push_back(RunSlam(&slam, *camera, traj));
  }
  int valid = 0;
  for (size_t i = 0; i < traj.size(); ++i) {
    const FrameResult& a = runs[0].results[i];
    const FrameResult& b = runs[1].results[i];
    ASSERT_EQ(a.state, b.state) << "frame " << i;
    ASSERT_EQ(a.pose_valid, b.pose_valid);
    if (!a.pose_valid) continue;
    ++valid;
    EXPECT_EQ(a.T_map_cam.matrix(), b.T_map_cam.matrix()) << "frame " << i;
  }
  EXPECT_GT(valid, 40);
}

TEST(SlamSystem, LostOnBlankFramesThenRelocalised) {
  const auto camera = MakeCamera(320, 240);
  SlamSystem slam(camera, SingleThread());
  const auto traj = testing::SweepTrajectory(9.0);
  const SlamRun run = RunSlam(&slam, *camera, traj, [](int i) { return i >= 100 && i < 120; });
  const int lost = FirstFrameIn(run, TrackingState::kLost, 90);
  ASSERT_GE(lost, 100);
  EXPECT_LE(lost, 101);
  EXPECT_FALSE(run.results[lost].reason.empty());
  for (int i = lost; i < 120; ++i) EXPECT_FALSE(run.results[i].pose_valid);
  const int reloc = FirstFrameIn(run, TrackingState::kRelocalised, 120);
  ASSERT_GE(reloc, 120) << run.results[125].reason;
  EXPECT_LE(reloc, 125) << "relocalisation took more than 5 frames";
  for (int i = reloc; i < static_cast<int>(run.results.size()); ++i) {
    EXPECT_TRUE(run.results[i].pose_valid) << "frame " << i << ": " << run.results[i].reason;
  }
  const Accuracy acc = Evaluate(run);
  std::printf("blackout: lost at %d (%s), relocalised at %d, ATE %.4f m over %.2f m\n", lost,
              run.results[lost].reason.c_str(), reloc, acc.ate_rmse_m, acc.path_length_m);
  EXPECT_LT(acc.ate_rmse_m, 0.02 * acc.path_length_m);
}

// The camera flies on into a room the map has never seen (another texture): relocalisation
// cannot succeed there, so after reinit_after_lost_s of such (usable) images the map is given
// up, the frame says so, and a new map is initialised whose poses carry the next map index.
TEST(SlamSystem, GivesUpAMapThatCannotBeRelocalisedAndStartsANewOne) {
  const auto camera = MakeCamera(320, 240);
  SlamOptions options = SingleThread();
  options.reinit_after_lost_s = 1.0;
  SlamSystem slam(camera, options);
  const SyntheticRoom other(/*seed=*/77);
  const auto traj = testing::SweepTrajectory(12.0);
  std::vector<FrameResult> results;
  for (int i = 0; i < static_cast<int>(traj.size()); ++i) {
    const cv::Mat image = i < 100 ? Room().Render(*camera, traj[i].T_world_cam)
                                  : other.Render(*camera, traj[i].T_world_cam);
    results.push_back(slam.ProcessFrame(traj[i].t_ns, image));
  }
  int first_tracked = -1, lost = -1, given_up = -1, second_map = -1;
  for (int i = 0; i < static_cast<int>(results.size()); ++i) {
    const FrameResult& r = results[i];
    if (first_tracked < 0 && r.pose_valid) first_tracked = i;
    if (lost < 0 && i >= 100 && r.state == TrackingState::kLost) lost = i;
    if (given_up < 0 && r.reason.find("given up") != std::string::npos) given_up = i;
    if (second_map < 0 && r.pose_valid && r.map_index == 1) second_map = i;
  }
  ASSERT_GE(first_tracked, 0);
  EXPECT_EQ(results[first_tracked].map_index, 0);
  ASSERT_GE(lost, 100) << "the other room must not be tracked in the first map";
  EXPECT_LE(lost, 103);
  ASSERT_GT(given_up, lost) << results.back().reason;
  // 1 s of usable images lost (20 frames), a frame or two of slack for the first ones.
  EXPECT_GE(given_up - lost, 19);
  EXPECT_LE(given_up - lost, 23);
  EXPECT_EQ(results[given_up].state, TrackingState::kInitialising);
  EXPECT_FALSE(results[given_up].pose_valid);
  ASSERT_GT(second_map, given_up) << results.back().reason;
  for (int i = lost; i < second_map; ++i) EXPECT_FALSE(results[i].pose_valid) << "frame " << i;
  for (int i = second_map; i < static_cast<int>(results.size()); ++i) {
    EXPECT_EQ(results[i].map_index, 1) << "frame " << i;
  }
  EXPECT_TRUE(results.back().pose_valid) << results.back().reason;
  std::printf("given up at frame %d (%s), new map at frame %d\n", given_up,
              results[given_up].reason.c_str(), second_map);
}

// Black frames are not images the map could be found in: however long they last, the map is
// not given up, and it is relocalised into when the images return.
TEST(SlamSystem, BlackFramesDoNotGiveUpTheMap) {
  const auto camera = MakeCamera(320, 240);
  SlamOptions options = SingleThread();
  options.reinit_after_lost_s = 0.5;
  SlamSystem slam(camera, options);
  const auto traj = testing::SweepTrajectory(9.0);
  const SlamRun run = RunSlam(&slam, *camera, traj, [](int i) { return i >= 100 && i < 120; });
  for (const FrameResult& r : run.results) {
    EXPECT_EQ(r.reason.find("given up"), std::string::npos) << r.reason;
    EXPECT_EQ(r.map_index, 0);
  }
  const int reloc = FirstFrameIn(run, TrackingState::kRelocalised, 120);
  ASSERT_GE(reloc, 120) << run.results[125].reason;
  EXPECT_LE(reloc, 125);
}

// Few query corners (100 instead of 1000) and 32 inliers required, after a blackout during a
// faster part of the flight: one keyframe's descriptors give 30-40 matches, so PnP alone is
// borderline and weak PnPs (12-31 inliers) are handed to the verification by the candidate's
// local map. That verification must never delay or break relocalisation: within 5 frames, no
// later than PnP alone, with poses that agree with the truth. (Measured: both on frame 121; the
// gain shows on the room flights, docs/slam.md.)
TEST(SlamSystem, LocalMapVerificationRelocalisesNoLaterThanPnpAlone) {
  const auto camera = MakeCamera(320, 240);
  const auto traj = testing::SweepTrajectory(9.0, /*speed_scale=*/1.6);
  auto blank = [](int i) { return i >= 100 && i < 120; };
  std::vector<int> reloc_frame;
  for (const bool verify : {false, true}) {
    SlamOptions options = SingleThread();
    options.reloc_max_features = 100;
    options.reloc_min_matches = 32;
    if (!verify) options.reloc_min_pnp_inliers = options.reloc_min_matches;
    SlamSystem slam(camera, options);
    const SlamRun run = RunSlam(&slam, *camera, traj, blank);
    const int reloc = FirstFrameIn(run, TrackingState::kRelocalised, 120);
    reloc_frame.push_back(reloc < 0 ? 1000 : reloc);
    std::printf("verification %s: relocalised at frame %d (%s)\n", verify ? "on" : "off", reloc,
                reloc >= 0 ? run.results[reloc].reason.c_str() : run.results.back().reason.c_str());
    if (verify) {
      ASSERT_GE(reloc, 120) << run.results[125].reason;
      EXPECT_LE(reloc, 125);
      const Accuracy acc = Evaluate(run);
      EXPECT_LT(acc.ate_rmse_m, 0.02 * acc.path_length_m);
    }
  }
  EXPECT_LE(reloc_frame[1], reloc_frame[0]);
}

TEST(SlamSystem, SavedMapRelocalisesASecondRun) {
  const auto camera = MakeCamera(320, 240);
  const auto traj = testing::SweepTrajectory(8.0);
  std::stringstream file;
  Accuracy first;
  std::vector<FrameResult> first_results;
  {
    SlamSystem slam(camera, SingleThread());
    const SlamRun run = RunSlam(&slam, *camera, traj);
    first = Evaluate(run);
    first_results = run.results;
    slam.SaveMap(file);
  }
  SlamSystem second(camera, SingleThread());
  second.LoadMap(file);
  EXPECT_GE(second.Keyframes().size(), 3u);
  EXPECT_GT(second.MapPoints().size(), 100u);
  // The second run starts in the middle of the first one's path.
  const std::vector<PoseSample> later(traj.begin() + 80, traj.begin() + 120);
  std::vector<PoseSample> shifted = later;
  for (PoseSample& s : shifted) s.t_ns += 100'000'000'000LL;
  const SlamRun run = RunSlam(&second, *camera, shifted);
  ASSERT_EQ(run.results.front().state, TrackingState::kRelocalised) << run.results.front().reason;
  int valid = 0;
  double max_error = 0.0;
  for (size_t i = 0; i < run.results.size(); ++i) {
    if (!run.results[i].pose_valid) continue;
    ++valid;
    const Eigen::Vector3d p_world = first.S_world_map * run.results[i].T_map_cam.translation();
    max_error = std::max(max_error, (p_world - later[i].T_world_cam.translation()).norm());
  }
  EXPECT_EQ(valid, static_cast<int>(run.results.size()));
  std::printf("second run in the saved map: max position error %.4f m\n", max_error);
  EXPECT_LT(max_error, 0.05);
}

TEST(SlamSystem, LoadMapRejectsAnotherCamera) {
  const auto camera = MakeCamera(320, 240);
  std::stringstream file;
  {
    SlamSystem slam(camera, SingleThread());
    RunSlam(&slam, *camera, testing::SweepTrajectory(3.0));
    slam.SaveMap(file);
  }
  SlamSystem other(MakeCamera(160, 120), SingleThread());
  EXPECT_THAT([&] { other.LoadMap(file); },
              ThrowsMessage<InputError>(HasSubstr("320x240 camera, this camera is 160x120")));
  std::stringstream garbage(std::string(100, 'x'));
  EXPECT_THAT([&] { other.LoadMap(garbage); },
              ThrowsMessage<InputError>(HasSubstr("not a mavis slam map")));
}

TEST(SlamSystem, MappingThreadTracksASweep) {
  const auto camera = MakeCamera(320, 240);
  SlamSystem slam(camera, SlamOptions{});
  const SlamRun run = RunSlam(&slam, *camera, testing::SweepTrajectory(8.0));
  const int init = FirstFrameIn(run, TrackingState::kTracking);
  ASSERT_GE(init, 0);
  for (int i = init; i < static_cast<int>(run.results.size()); ++i) {
    EXPECT_TRUE(run.results[i].pose_valid) << "frame " << i << ": " << run.results[i].reason;
  }
  const Accuracy acc = Evaluate(run);
  std::printf("threaded: ATE %.4f m over %.2f m\n", acc.ate_rmse_m, acc.path_length_m);
  EXPECT_LT(acc.ate_rmse_m, 0.015 * acc.path_length_m);
}

}  // namespace
}  // namespace mavis::slam
