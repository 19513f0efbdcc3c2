// The metric world frame from fiducial markers on rendered images (issue 9): three AprilTag
// markers (0.4 m) hang on the south wall of the `arena` scene; two cameras side by side on a
// 1.5 m circle look at it and move slowly along the circle. CoSLAM runs without start poses, so
// its map is camera 0's first frame with a unit baseline; the markers' corners, triangulated in
// that map from both cameras' detections, give S_world_map by scale + Kabsch. Asserted: the
// cameras' trajectories through S_world_map against the truth, and the scale against the true
// baseline. Skips when no OpenGL context can be created.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "arena_circle_camera.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/coslam/co_slam_system.h"
#include "mavis/coslam/marker_frame.h"
#include "mavis/features/april_tag.h"
#include "mavis/sim/camera_renderer.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/scene_builder.h"
#include "mavis/sim/scene_generators.h"
#include "mavis/sim/scene_markers.h"

namespace mavis {
namespace {

constexpr double kRateHz = 10.0;
constexpr double kDurationS = 4.0;
constexpr double kRadiusM = 1.5;
constexpr double kDegToRad = M_PI / 180.0;

// Camera c on the circle, looking radially outwards and 5 deg down: at -100 / -80 deg (facing
// the south wall), both moving 3 deg/s.
SE3d CameraPose(int camera, double t_s) {
  const double angle_deg = (camera == 0 ? -100.0 : -80.0) + 3.0 * t_s;
  return testing::OutwardCameraOnCircle(angle_deg * kDegToRad, kRadiusM);
}

// Three markers on the south wall (y = -6), 5 mm in front of it, below the posters: two that
// both cameras see (x = 1.0, 2.0) and one that only camera 0 sees (x = -1.6: the pillar in front
// of the wall hides it from camera 1), triangulated from camera 0's own motion.
std::vector<coslam::KnownMarker> Markers() {
  const double x[3] = {-1.6, 1.0, 2.0};
  const double z[3] = {0.9, 1.2, 0.9};
  std::vector<coslam::KnownMarker> out;
  for (int k = 0; k < 3; ++k) {
    out.push_back(
        {20 + k, 0.4,
         features::UprightMarkerPose({x[k], -6.0 + 0.005, z[k]}, Eigen::Vector3d::UnitY())});
  }
  return out;
}

// The camera image with the detected markers outlined (corner 0, bottom-left, as a dot) and
// their ids.
void WriteFigure(const cv::Mat& grey, const std::vector<features::AprilTagDetection>& found,
                 const char* path) {
  cv::Mat colour;
  cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
  for (const features::AprilTagDetection& d : found) {
    std::vector<cv::Point> poly;
    for (const Eigen::Vector2d& c : d.corners_px)
      poly.emplace_back(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y())));
    cv::polylines(colour, poly, true, cv::Scalar(0, 200, 255), 2);
    cv::circle(colour, poly[0], 4, cv::Scalar(0, 0, 255), -1);
    cv::putText(colour, std::to_string(d.id), poly[3] + cv::Point(0, -6), cv::FONT_HERSHEY_SIMPLEX,
                0.6, cv::Scalar(0, 200, 255), 2);
  }
  cv::imwrite(path, colour);
}

TEST(CoSlamMarkersE2e, MarkersGiveTheMetricWorldFrameOfAMapWithoutStartPoses) {
  sim::SceneBuilder builder("arena_markers");
  {
    // The arena's meshes and materials, then the markers.
    const sim::Scene arena = sim::MakeArenaScene({.seed = 1});
    for (const sim::Texture& t : arena.textures) builder.AddTexture(t);
    for (const sim::Material& m : arena.materials) builder.AddMaterial(m.name, m.texture, m.albedo);
    for (const sim::Mesh& m : arena.meshes)
      builder.AddMesh(m.name, m, m.material, m.T_world_mesh, m.moving);
    builder.lighting() = arena.lighting;
  }
  const std::vector<coslam::KnownMarker> markers = Markers();
  for (const coslam::KnownMarker& m : markers)
    sim::AddAprilTagPlate(&builder, {m.id, m.size_m, m.T_world_marker});
  const sim::Scene scene = std::move(builder).Build();
  std::string error;
  auto renderer = sim::GlRenderer::Create(scene, {}, &error);
  if (!renderer) GTEST_SKIP() << "no OpenGL rendering on this machine: " << error;
  auto camera = std::make_shared<PinholeCamera>(Eigen::Vector4d(450, 450, 319.5, 239.5), 640, 480);
  std::vector<sim::CameraRenderer> renderers;
  for (int c = 0; c < 2; ++c) renderers.emplace_back(renderer.get(), camera);

  coslam::CoSlamSystem system({camera, camera});  // no start poses: a map up to scale
  const features::AprilTagDetector detector;
  coslam::MarkerWorldFrame frame(markers);
  const int steps = static_cast<int>(kDurationS * kRateHz);
  std::vector<std::vector<std::optional<SE3d>>> T_map_cam(steps,
                                                          std::vector<std::optional<SE3d>>(2));
  const char* figure = std::getenv("MAVIS_MARKERS_FIGURE");  // a PNG path, for the docs
  int detections = 0;
  int seen_by[2][3] = {{0, 0, 0}, {0, 0, 0}};
  for (int k = 0; k < steps; ++k) {
    const double t_s = k / kRateHz;
    const Timestamp t_ns = kNanosecondsPerSecond + FromSeconds(t_s);
    std::vector<cv::Mat> images;
    for (int c = 0; c < 2; ++c)
      images.push_back(renderers[c].Render(CameraPose(c, t_s), t_ns).grey);
    const coslam::CoSlamStep step = system.ProcessImages(t_ns, images);
    for (int c = 0; c < 2; ++c) {
      if (!step.cameras[c].pose_valid) continue;
      T_map_cam[k][c] = step.cameras[c].T_world_cam;
      const std::vector<features::AprilTagDetection> found = detector.Detect(images[c]);
      if (k == steps - 1 && c == 0 && figure != nullptr) WriteFigure(images[c], found, figure);
      detections += static_cast<int>(found.size());
      for (const auto& d : found) ++seen_by[c][d.id - 20];
      frame.Add(*camera, step.cameras[c].T_world_cam, found);
    }
  }
  const coslam::MarkerFrameResult r = frame.Solve();
  ASSERT_TRUE(r.ok) << r.reason;
  // Every camera's trajectory through S_world_map against the truth.
  std::vector<Eigen::Vector3d> errors;
  for (int k = 0; k < steps; ++k) {
    for (int c = 0; c < 2; ++c) {
      if (!T_map_cam[k][c]) continue;
      const SE3d T_world_cam = r.S_world_map.TransformPose(*T_map_cam[k][c]);
      errors.push_back(T_world_cam.translation() - CameraPose(c, k / kRateHz).translation());
    }
  }
  const int n = static_cast<int>(errors.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& e : errors) mean += e / n;
  double sq = 0.0, spread_sq = 0.0;
  for (const Eigen::Vector3d& e : errors) {
    sq += e.squaredNorm();
    spread_sq += (e - mean).squaredNorm();
  }
  const double rms_m = std::sqrt(sq / n);
  // The error's part that changes along the flight: the map's; the rest is the frame's.
  const double spread_m = std::sqrt(spread_sq / n);
  // The map's unit baseline is the cameras' first distance: its true length is the scale.
  const double true_baseline =
      (CameraPose(1, 0.0).translation() - CameraPose(0, 0.0).translation()).norm();
  const double scale_error = r.S_world_map.scale() / true_baseline - 1.0;
  std::printf(
      "markers: %d detections, %d markers / %d corners triangulated, alignment RMS %.4f m; scale "
      "%.4f (true baseline %.4f m, error %.2f %%); camera positions %.4f m RMS over %d poses, "
      "%.4f m about their mean error\n",
      detections, r.num_markers, r.num_corners, r.rms_m, r.S_world_map.scale(), true_baseline,
      100.0 * scale_error, rms_m, n, spread_m);
  for (int c = 0; c < 2; ++c)
    std::printf("camera %d saw markers 20/21/22 in %d / %d / %d of %d images\n", c, seen_by[c][0],
                seen_by[c][1], seen_by[c][2], steps);
  EXPECT_EQ(r.num_markers, 3);
  EXPECT_EQ(n, 2 * steps);
  EXPECT_LT(r.rms_m, 0.03);
  EXPECT_LT(std::abs(scale_error), 0.05);
  // Measured 0.036-0.10 m as the map changed, every time nearly all of it one offset shared by
  // all poses: the frame's rotation error (0.7-1.2 deg: corners of markers 4.5 m away, one of
  // them triangulated from camera 0's 0.3 m of motion alone) times that distance. The map's
  // own part, the error about its mean, stays below a centimetre.
  EXPECT_LT(rms_m, 0.12);
  EXPECT_LT(spread_m, 0.01);
}

}  // namespace
}  // namespace mavis
