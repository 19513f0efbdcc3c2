// CoSlamSystem on rendered images: two cameras orbit the centre of the `arena` scene while its
// textured target cylinder drives a circle; the start poses are known (the metric frame), and
// the per-camera ATE, the share of tracked steps, the dynamic points and the target position
// are compared with the simulator's truth. Skips when no OpenGL context can be created.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/cameras/pinhole_camera.h"
#include "mavis/coslam/co_slam_system.h"
#include "mavis/sim/camera_renderer.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/moving_target.h"
#include "mavis/sim/scene_generators.h"

namespace mavis {
namespace {

SE3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return SE3d(Eigen::Quaterniond(R), eye);
}

// Camera c on an orbit of radius 5.5 m around the arena centre, looking at the target's circle.
SE3d CameraPose(int camera, double t_s) {
  const double angle = -0.15 + 0.3 * camera + 0.08 * t_s;
  const Eigen::Vector3d eye(5.5 * std::cos(angle), 5.5 * std::sin(angle),
                            1.3 + 0.1 * std::sin(0.7 * t_s + camera));
  return LookAt(eye, Eigen::Vector3d(0.0, 0.0, 0.6));
}

TEST(CoSlamE2e, TwoOrbitingCamerasTrackAndLocateTheMovingTarget) {
  sim::Scene scene = sim::MakeArenaScene({.seed = 1});
  int target_mesh = -1;
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
    if (scene.meshes[i].name == "target") target_mesh = static_cast<int>(i);
  }
  ASSERT_GE(target_mesh, 0);
  std::string error;
  auto renderer = sim::GlRenderer::Create(scene, {}, &error);
  if (!renderer) GTEST_SKIP() << "no OpenGL rendering on this machine: " << error;

  auto camera = std::make_shared<PinholeCamera>(Eigen::Vector4d(450, 450, 319.5, 239.5), 640, 480);
  std::vector<sim::CameraRenderer> renderers;
  for (int c = 0; c < 2; ++c) renderers.emplace_back(renderer.get(), camera);
  sim::MovingTargetOptions motion;
  motion.path = sim::TargetPath::kCircle;
  motion.radius_m = 0.8;
  motion.speed_mps = 0.3;
  motion.height_m = 0.6;  // the cylinder mesh's origin is its centre
  const sim::MovingTarget target(motion);

  coslam::CoSlamOptions options;
  // A target cylinder seen from 5.5 m holds a few tens of features, of which a handful per
  // step are certain dynamic points (the thesis' 11 was for a target filling the image).
  options.target.min_points = 3;
  coslam::CoSlamSystem system({camera, camera}, options);
  std::vector<std::optional<SE3d>> start = {CameraPose(0, 0.0), CameraPose(1, 0.0)};
  system.SetKnownStartPoses(start);

  const double rate_hz = 20.0;
  const int frames = 160;  // 8 s
  std::vector<double> sq(2, 0.0);
  std::vector<int> tracked(2, 0);
  double target_sq = 0.0, surface_sq = 0.0, point_sq_near = 0.0;
  int target_steps = 0, steps_with_dynamic = 0;
  long num_dynamic = 0, num_near = 0;
  coslam::CoSlamTimings sum{};
  int timed = 0;
  for (int k = 0; k < frames; ++k) {
    const double t_s = k / rate_hz;
    const Timestamp t_ns = kNanosecondsPerSecond + FromSeconds(t_s);
    const SE3d T_world_target = target.PoseAt(FromSeconds(t_s));
    renderer->SetMeshPose(target_mesh, T_world_target);
    std::vector<cv::Mat> images;
    for (int c = 0; c < 2; ++c)
      images.push_back(renderers[c].Render(CameraPose(c, t_s), t_ns).grey);
    const coslam::CoSlamStep step = system.ProcessImages(t_ns, images);
    if (k > 0) {  // the first step also initialises
      sum.front_end_ms += step.timings.front_end_ms;
      sum.pose_ms += step.timings.pose_ms;
      sum.classify_ms += step.timings.classify_ms;
      sum.grouping_ms += step.timings.grouping_ms;
      sum.mapping_ms += step.timings.mapping_ms;
      sum.ba_ms += step.timings.ba_ms;
      sum.total_ms += step.timings.total_ms;
      ++timed;
    }
    for (int c = 0; c < 2; ++c) {
      if (!step.cameras[c].pose_valid) continue;
      sq[c] += (step.cameras[c].T_world_cam.translation() - CameraPose(c, t_s).translation())
                   .squaredNorm();
      ++tracked[c];
    }
    // Dynamic points against the target: inside its cylinder (radius 0.3 m, 1.2 m tall) give
    // or take 10 cm.
    const Eigen::Vector3d centre = T_world_target.translation();
    for (const coslam::DynamicPoint& d : step.dynamic_points) {
      const Eigen::Vector3d r = d.p_world - centre;
      ++num_dynamic;
      if (r.head<2>().norm() < 0.4 && std::abs(r.z()) < 0.7) {
        ++num_near;
        const double radial = r.head<2>().norm() - 0.3;
        point_sq_near += radial * radial;
      }
    }
    steps_with_dynamic += !step.dynamic_points.empty();
    if (step.target.measured) {
      const Eigen::Vector3d r = step.target.p_world - centre;
      target_sq += r.squaredNorm();
      // The medoid is a surface point: its distance to the surface is the estimation error.
      const double surface = std::max(r.head<2>().norm() - 0.3, std::abs(r.z()) - 0.6);
      surface_sq += surface > 0.0 ? surface * surface : 0.0;
      ++target_steps;
    }
  }
  std::vector<double> ate(2);
  for (int c = 0; c < 2; ++c) {
    ate[c] = std::sqrt(sq[c] / std::max(1, tracked[c]));
    std::printf("camera %d: tracked %d of %d steps, ATE %.3f m\n", c, tracked[c], frames, ate[c]);
  }
  const double target_rms = std::sqrt(target_sq / std::max(1, target_steps));
  std::printf("dynamic points: %ld over %d steps, %ld on the target (radial RMS %.3f m)\n",
              num_dynamic, steps_with_dynamic, num_near,
              std::sqrt(point_sq_near / std::max(1L, num_near)));
  const double surface_rms = std::sqrt(surface_sq / std::max(1, target_steps));
  std::printf(
      "target measured on %d steps, position RMS %.3f m to the axis centre, %.3f m "
      "outside the cylinder\n",
      target_steps, target_rms, surface_rms);
  std::printf(
      "mean ms per step: total %.1f (front end %.1f, pose %.1f, classify %.1f, "
      "grouping %.2f, mapping %.1f, BA %.1f)\n",
      sum.total_ms / timed, sum.front_end_ms / timed, sum.pose_ms / timed, sum.classify_ms / timed,
      sum.grouping_ms / timed, sum.mapping_ms / timed, sum.ba_ms / timed);
  for (int c = 0; c < 2; ++c) {
    EXPECT_GE(tracked[c], frames * 9 / 10);
    EXPECT_LT(ate[c], 0.05);  // measured 0.013 / 0.024 m
  }
  EXPECT_GT(num_near, num_dynamic * 7 / 10);  // measured 85%: ghosts of wrong matches remain
  EXPECT_GT(target_steps, frames / 4);
  EXPECT_LT(target_rms, 0.6);  // includes the 0.3 m radius: the medoid is on the surface
  EXPECT_LT(surface_rms, 0.2);
}

}  // namespace
}  // namespace mavis
