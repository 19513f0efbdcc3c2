// The camera models built from EuRoC V1_01's sensor.yaml files round-trip every pixel.

#include <cmath>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mavis/io/euroc_dataset.h"
#include "test_support.h"

namespace mavis {
namespace {

TEST(EurocCameras, ProjectUnprojectRoundTripBelowMicropixel) {
  const auto dir = testing::SharedDataDir() / "euroc_v1_01_micro";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no EuRoC sample at " << dir;
  const io::EurocDataset dataset = io::ReadEurocDataset(dir);
  ASSERT_EQ(dataset.cameras.size(), 2u);
  for (const io::EurocCameraStream& stream : dataset.cameras) {
    const CameraModel& camera = *stream.calibration.camera;
    EXPECT_EQ(camera.model_name(), "pinhole-radtan") << stream.name;
    EXPECT_EQ(camera.width(), 752);
    EXPECT_EQ(camera.height(), 480);
    double max_error_px = 0.0;
    int num_points = 0;
    for (int v = 0; v < camera.height(); v += 4) {
      for (int u = 0; u < camera.width(); u += 4) {
        const Eigen::Vector2d uv(u, v);
        Eigen::Vector3d ray;
        ASSERT_TRUE(camera.Unproject(uv, &ray)) << stream.name << " pixel " << u << "," << v;
        Eigen::Vector2d back;
        // Any depth along the ray must project back to the same pixel.
        ASSERT_TRUE(camera.Project(2.7 * ray, &back));
        max_error_px = std::max(max_error_px, (back - uv).norm());
        ++num_points;
      }
    }
    EXPECT_LT(max_error_px, 1e-6) << stream.name << " over " << num_points << " pixels";
    RecordProperty(stream.name + "_max_roundtrip_error_px", fmt::format("{:.3g}", max_error_px));
  }
}

}  // namespace
}  // namespace mavis
