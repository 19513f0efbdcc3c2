// Camera groups split and merge on rendered images (issue 9): two cameras on a 1.5 m circle
// around the centre of the `arena` scene look outwards, side by side at the south wall; then
// they drive apart around the circle (one west, one east), each mapping the walls it sees alone,
// and meet again at the north-west corner, which both have mapped on their own. Asserted: the
// split, that both keep tracking while they map alone, the merge when they meet, and that the
// merged map holds the two cameras where they are relative to each other (and is no worse than
// the same run without the map merge). Skips when no OpenGL context can be created.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "arena_circle_camera.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/coslam/co_slam_system.h"
#include "mavis/sim/camera_renderer.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/scene_generators.h"

namespace mavis {
namespace {

constexpr double kRateHz = 10.0;
constexpr double kDurationS = 20.0;
constexpr double kRadiusM = 1.5;
constexpr double kDegToRad = M_PI / 180.0;

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Angle of camera c on the circle: side by side at the south (-100 and -80 deg) for 2 s, then
// apart over 12 s to the north (camera 0 through the west, camera 1 through the east), where
// they end 20 deg apart; a slow common motion all the time gives each camera parallax.
double CircleAngle(int camera, double t_s) {
  const double apart = 160.0 * SmoothStep((t_s - 2.0) / 12.0);
  const double start = camera == 0 ? -100.0 : -80.0;
  const double sign = camera == 0 ? -1.0 : 1.0;
  return (start + sign * apart + 3.0 * t_s) * kDegToRad;
}

// The camera at its circle position looking radially outwards, 5 deg down, z up in the world.
SE3d CameraPose(int camera, double t_s) {
  return testing::OutwardCameraOnCircle(CircleAngle(camera, t_s), kRadiusM);
}

struct GroupEventAt {
  double t_s = 0.0;
  coslam::GroupEvent::Kind kind = coslam::GroupEvent::Kind::kSplit;
};

struct RunResult {
  bool rendered = false;
  std::string skip_reason;
  std::vector<GroupEventAt> events;
  std::vector<coslam::MapMergeReport> merges;
  double merge_t_s = -1.0;                          // the first merge, -1: none
  std::vector<double> ate_after_merge_m{0.0, 0.0};  // from window_start_s on
  double relative_error_m = 0.0;  // RMS of the camera 1 - camera 0 position error, same window
  std::vector<int> tracked{0, 0};
  int num_groups_last = 0;
  double grouping_ms_mean = 0.0, grouping_ms_max = 0.0;  // includes the cross-group PnP
};

// window_start_s < 0: the window of the errors starts at the first merge (else at 15 s).
RunResult RunScenario(bool map_merge, double window_start_s, const std::string& csv_path = "") {
  RunResult out;
  sim::Scene scene = sim::MakeArenaScene({.seed = 1});
  std::string error;
  auto renderer = sim::GlRenderer::Create(scene, {}, &error);
  if (!renderer) {
    out.skip_reason = "no OpenGL rendering on this machine: " + error;
    return out;
  }
  out.rendered = true;
  auto camera = std::make_shared<PinholeCamera>(Eigen::Vector4d(450, 450, 319.5, 239.5), 640, 480);
  std::vector<sim::CameraRenderer> renderers;
  for (int c = 0; c < 2; ++c) renderers.emplace_back(renderer.get(), camera);

  coslam::MapMergeOptions merge_options;
  // Without: no cross-group evidence either, so the groups stay apart and map alone (merging
  // the groups without correcting their maps would make their drifted copies fight in the BA).
  merge_options.merge_maps = map_merge;
  merge_options.detect_across_groups = map_merge;
  // The default 8 deg of parallax for a camera's own points (it maps alone after the split) let
  // camera 1 run out of map points at 10.8 s on this tight circle; 5 deg keeps both mapping.
  coslam::CoSlamOptions options;
  options.intra_min_angle_deg = 5.0;
  // CoSLAM's 0.5 of the image for a merge is more than these views can show: a camera's mapped
  // points cover 0.57-0.62 of its image here, and 20 deg apart the other camera sees 0.39-0.41
  // of the image of them (measured at 15-19 s).
  options.grouping.merge_min_area_ratio = 0.3;
  coslam::CoSlamSystem system({camera, camera}, options, {}, merge_options);
  std::vector<std::optional<SE3d>> start = {CameraPose(0, 0.0), CameraPose(1, 0.0)};
  system.SetKnownStartPoses(start);

  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    csv << "t_s,camera,group,valid,x,y,z,x_true,y_true,z_true\n";
  }
  const int frames = static_cast<int>(kDurationS * kRateHz);
  std::vector<double> sq(2, 0.0);
  std::vector<int> n_after(2, 0);
  double sq_relative = 0.0;
  int n_relative = 0;
  std::vector<coslam::CameraState> last_state(2, coslam::CameraState::kInitialising);
  for (int k = 0; k < frames; ++k) {
    const double t_s = k / kRateHz;
    const Timestamp t_ns = kNanosecondsPerSecond + FromSeconds(t_s);
    std::vector<cv::Mat> images;
    for (int c = 0; c < 2; ++c)
      images.push_back(renderers[c].Render(CameraPose(c, t_s), t_ns).grey);
    const coslam::CoSlamStep step = system.ProcessImages(t_ns, images);
    out.grouping_ms_mean += step.timings.grouping_ms / frames;
    out.grouping_ms_max = std::max(out.grouping_ms_max, step.timings.grouping_ms);
    for (const coslam::GroupEvent& e : step.group_events) {
      out.events.push_back({t_s, e.kind});
      if (e.kind == coslam::GroupEvent::Kind::kMerge && out.merge_t_s < 0.0) out.merge_t_s = t_s;
    }
    for (const coslam::MapMergeReport& m : step.map_merges) out.merges.push_back(m);
    const double window_s =
        window_start_s >= 0.0 ? window_start_s : (out.merge_t_s >= 0.0 ? out.merge_t_s : 1e9);
    if (t_s >= window_s && step.cameras[0].pose_valid && step.cameras[1].pose_valid) {
      const Eigen::Vector3d estimated =
          step.cameras[1].T_world_cam.translation() - step.cameras[0].T_world_cam.translation();
      const Eigen::Vector3d truth =
          CameraPose(1, t_s).translation() - CameraPose(0, t_s).translation();
      sq_relative += (estimated - truth).squaredNorm();
      ++n_relative;
    }
    for (int c = 0; c < 2; ++c) {
      const coslam::CameraResult& r = step.cameras[c];
      if (r.state != last_state[c]) {
        std::printf("  %.1f s camera %d: %s (%s)\n", t_s, c,
                    std::string(coslam::ToString(r.state)).c_str(), r.reason.c_str());
        last_state[c] = r.state;
      }
      const Eigen::Vector3d truth = CameraPose(c, t_s).translation();
      if (csv.is_open()) {
        const Eigen::Vector3d p = r.T_world_cam.translation();
        csv << t_s << ',' << c << ',' << r.group_id << ',' << (r.pose_valid ? 1 : 0) << ',' << p.x()
            << ',' << p.y() << ',' << p.z() << ',' << truth.x() << ',' << truth.y() << ','
            << truth.z() << '\n';
      }
      if (!r.pose_valid) continue;
      ++out.tracked[c];
      if (t_s >= window_s) {
        sq[c] += (r.T_world_cam.translation() - truth).squaredNorm();
        ++n_after[c];
      }
    }
    out.num_groups_last = static_cast<int>(step.groups.size());
  }
  for (int c = 0; c < 2; ++c) {
    out.ate_after_merge_m[c] = n_after[c] > 0 ? std::sqrt(sq[c] / n_after[c]) : 1e9;
  }
  out.relative_error_m = n_relative > 0 ? std::sqrt(sq_relative / n_relative) : 1e9;
  return out;
}

void Print(const char* name, const RunResult& r) {
  for (const GroupEventAt& e : r.events) {
    std::printf("%s: %s at %.1f s\n", name,
                e.kind == coslam::GroupEvent::Kind::kSplit ? "split" : "merge", e.t_s);
  }
  for (const coslam::MapMergeReport& m : r.merges) {
    std::printf(
        "%s: map merge at frame %ld: %d candidate pairs, %d inliers, %d fused, correction "
        "%.3f m / %.2f deg / scale %.4f, PnP RMS %.2f px (%s)\n",
        name, static_cast<long>(m.frame), m.num_candidates, m.num_inliers, m.num_fused,
        m.correction_translation_m, m.correction_rotation_deg, m.correction_scale, m.pnp_rms_px,
        m.applied_correction ? "applied" : m.reason.c_str());
  }
  std::printf(
      "%s: tracked %d / %d of %d steps; from the merge on: ATE %.3f / %.3f m, camera 1 - camera 0 "
      "position error %.3f m RMS\n",
      name, r.tracked[0], r.tracked[1], static_cast<int>(kDurationS * kRateHz),
      r.ate_after_merge_m[0], r.ate_after_merge_m[1], r.relative_error_m);
  std::printf("%s: grouping stage (with the cross-group matching) %.2f ms mean, %.2f ms max\n",
              name, r.grouping_ms_mean, r.grouping_ms_max);
}

TEST(CoSlamGroupsE2e, CamerasSplitWhenLookingApartAndMergeWhenTheyMeetAgain) {
  const char* csv_dir = std::getenv("MAVIS_GROUPS_CSV_DIR");  // for the docs figure
  const RunResult r = RunScenario(true, -1.0, csv_dir ? std::string(csv_dir) + "/groups.csv" : "");
  if (!r.rendered) GTEST_SKIP() << r.skip_reason;
  Print("groups", r);
  // Side by side at the south wall they are one group; they split once they look apart (4.5 s
  // measured: 40 deg apart on the circle).
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.front().kind, coslam::GroupEvent::Kind::kSplit);
  EXPECT_GT(r.events.front().t_s, 2.0);
  EXPECT_LT(r.events.front().t_s, 8.0);
  const int steps = static_cast<int>(kDurationS * kRateHz);
  for (int c = 0; c < 2; ++c) EXPECT_EQ(r.tracked[c], steps) << "camera " << c;
  // They merge once their views overlap again near the corner they reach from both sides
  // (14.1 s measured) and stay merged.
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[1].kind, coslam::GroupEvent::Kind::kMerge);
  EXPECT_GT(r.merge_t_s, 12.0);
  ASSERT_EQ(r.merges.size(), 1u);
  EXPECT_EQ(r.num_groups_last, 1);
  // The merged map holds the cameras where they are relative to each other. The maps the groups
  // built apart now drift so little (camera-to-camera 0.009 m at the merge, 0.204 m before
  // bundle adjustment saw the parallax of its new points) that the merge finds no correction to
  // make (9 descriptor matches, need 10): the correction itself is tested on a drifted map in
  // map_merge_test.cc.
  EXPECT_LT(r.relative_error_m, 0.03);
  for (int c = 0; c < 2; ++c) EXPECT_LT(r.ate_after_merge_m[c], 0.05) << "camera " << c;

  // The same flight without the map merge, errors over the same window: the merge never makes
  // them worse (measured: camera-to-camera 0.009 against 0.009 m, ATE 0.020 / 0.021 against
  // 0.020 / 0.021 m).
  const RunResult apart = RunScenario(
      false, r.merge_t_s, csv_dir ? std::string(csv_dir) + "/groups_without_merge.csv" : "");
  Print("without the map merge", apart);
  EXPECT_LT(r.relative_error_m, apart.relative_error_m + 0.01);
  for (int c = 0; c < 2; ++c) {
    EXPECT_LT(r.ate_after_merge_m[c], apart.ate_after_merge_m[c] + 0.05) << "camera " << c;
  }
}

}  // namespace
}  // namespace mavis
