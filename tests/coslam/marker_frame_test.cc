// The metric world frame from AprilTag markers (marker_frame.h): corners seen by cameras whose
// map-frame poses are a known similarity away from the world are triangulated and aligned back
// to the markers' placement; too few markers and a wrong placement are reported.

#include "mavis/coslam/marker_frame.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "co_slam_synthetic_scene.h"
#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/cameras/pinhole_camera.h"

namespace mavis::coslam {
namespace {

// Three markers on a wall at y = 4, facing -y (towards the cameras), 0.4 m.
std::vector<KnownMarker> Markers() {
  std::vector<KnownMarker> out;
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3d R;
    R << -1, 0, 0, 0, 0, -1, 0, 1, 0;  // x = -x_world, y = z_world, z = -y_world
    out.push_back(
        {10 + k, 0.4,
         SE3d(Eigen::Quaterniond(R), Eigen::Vector3d(-1.5 + 1.5 * k, 4.0, 1.2 + 0.2 * k))});
  }
  return out;
}

// The map is the world through S_map_world (a monocular map's arbitrary frame and scale).
Sim3d MapFromWorld() {
  return Sim3d(
      0.37,
      SO3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.2, 1, 0.3).normalized()))),
      Eigen::Vector3d(0.4, -1.0, 2.0));
}

// Detections of `markers` by a camera at T_world_cam, with pixel noise.
std::vector<features::AprilTagDetection> Detect(const CameraModel& camera, const SE3d& T_world_cam,
                                                const std::vector<KnownMarker>& markers, Rng* rng) {
  std::vector<features::AprilTagDetection> out;
  for (const KnownMarker& m : markers) {
    features::AprilTagDetection d;
    d.id = m.id;
    bool seen = true;
    const auto corners = features::AprilTagCorners(m.size_m);
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector2d uv;
      seen = seen && camera.Project(T_world_cam.inverse() * (m.T_world_marker * corners[k]), &uv);
      d.corners_px[k] = uv + Eigen::Vector2d(rng->Gaussian(0, 0.3), rng->Gaussian(0, 0.3));
    }
    if (seen) out.push_back(d);
  }
  return out;
}

struct Flight {
  std::shared_ptr<PinholeCamera> camera =
      std::make_shared<PinholeCamera>(Eigen::Vector4d(450, 450, 319.5, 239.5), 640, 480);
  std::vector<SE3d> T_world_cam;
  Flight() {
    for (int i = 0; i < 10; ++i) {
      T_world_cam.push_back(testing::LookAt({-0.5 + 0.1 * i, -1.0, 1.3}, {0.0, 4.0, 1.4}));
      T_world_cam.push_back(testing::LookAt({0.8 + 0.1 * i, -1.0, 1.3}, {0.0, 4.0, 1.4}));
    }
  }
};

TEST(MarkerWorldFrame, RecoversTheMapsSimilarityFromThreeMarkers) {
  const Flight f;
  const std::vector<KnownMarker> markers = Markers();
  MarkerWorldFrame frame(markers);
  const Sim3d S_map_world = MapFromWorld();
  Rng rng(3);
  for (const SE3d& T : f.T_world_cam) {
    const auto detections = Detect(*f.camera, T, markers, &rng);
    ASSERT_EQ(detections.size(), 3u);
    frame.Add(*f.camera, S_map_world.TransformPose(T), detections);
  }
  const MarkerFrameResult r = frame.Solve();
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.num_markers, 3);
  EXPECT_EQ(r.num_corners, 12);
  const Sim3d error = r.S_world_map * S_map_world;  // identity when right
  std::printf("scale error %.5f, rotation %.4f deg, translation %.4f m, RMS %.4f m\n",
              error.scale() - 1.0, error.rotation().Log().norm() * 180.0 / M_PI,
              error.translation().norm(), r.rms_m);
  EXPECT_NEAR(error.scale(), 1.0, 0.01);
  EXPECT_LT(error.rotation().Log().norm() * 180.0 / M_PI, 0.5);
  EXPECT_LT(error.translation().norm(), 0.03);
  EXPECT_LT(r.rms_m, 0.01);
}

TEST(MarkerWorldFrame, ReportsTooFewMarkersAndAWrongPlacement) {
  const Flight f;
  std::vector<KnownMarker> markers = Markers();
  Rng rng(4);
  {
    // Only marker 10 is known: one marker's corners are too few.
    MarkerWorldFrame frame({markers[0]});
    for (const SE3d& T : f.T_world_cam)
      frame.Add(*f.camera, T, Detect(*f.camera, T, markers, &rng));
    const MarkerFrameResult r = frame.Solve();
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("need 8 on 2 or more"), std::string::npos) << r.reason;
    EXPECT_GT(frame.num_unknown_detections(), 0);
  }
  {
    // Marker 12 is 0.5 m from where the list says.
    std::vector<KnownMarker> wrong = markers;
    wrong[2].T_world_marker =
        SE3d(wrong[2].T_world_marker.rotation(),
             wrong[2].T_world_marker.translation() + Eigen::Vector3d(0.5, 0, 0));
    MarkerWorldFrame frame(wrong);
    for (const SE3d& T : f.T_world_cam)
      frame.Add(*f.camera, T, Detect(*f.camera, T, markers, &rng));
    const MarkerFrameResult r = frame.Solve();
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("wrong placement"), std::string::npos) << r.reason;
  }
  {
    MarkerWorldFrame frame(markers);
    EXPECT_FALSE(frame.Solve().ok);  // nothing seen
  }
  EXPECT_THROW(MarkerWorldFrame({markers[0], markers[0]}), InvalidOptions);
  KnownMarker bad = markers[0];
  bad.size_m = 0.0;
  EXPECT_THROW(MarkerWorldFrame({bad}), InvalidOptions);
}

}  // namespace
}  // namespace mavis::coslam
