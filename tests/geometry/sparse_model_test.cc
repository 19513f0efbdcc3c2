#include "mavis/geometry/sparse_model.h"

#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/rng.h"
#include "optimization_scenes.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::RandomPointInView;

// Two cameras (one distorted), three images (two registered), 50 points seen by both
// registered images, observations projected exactly (radtan written out independently of the
// model code: OpenCV's formula with r^2 = x^2 + y^2).
SparseModel MakeModel() {
  SparseModel model;
  model.cameras.push_back({.id = 3,
                           .width = 640,
                           .height = 480,
                           .fx = 500.0,
                           .fy = 505.0,
                           .cx = 320.0,
                           .cy = 240.0,
                           .radtan = Eigen::Vector4d::Zero()});
  model.cameras.push_back({.id = 7,
                           .width = 752,
                           .height = 480,
                           .fx = 458.0,
                           .fy = 457.0,
                           .cx = 367.0,
                           .cy = 248.0,
                           .radtan = Eigen::Vector4d(-0.28, 0.07, 2e-4, 1.8e-5)});
  Rng rng(/*seed=*/41);
  const std::uint32_t camera_ids[] = {3, 7, 7};
  for (std::uint32_t k = 0; k < 3; ++k) {
    SparseImage image;
    image.id = 10 + k;
    image.camera_id = camera_ids[k];
    image.name = "img" + std::to_string(k) + ".png";
    image.registered = k < 2;
    image.T_cam_world = SE3d(SO3d::Exp(0.05 * rng.Gaussian3()), Eigen::Vector3d(-0.3 * k, 0, 0));
    model.images.push_back(image);
  }
  for (int j = 0; j < 50; ++j) {
    SparsePoint point;
    point.id = 100 + j;
    point.point_world = RandomPointInView(rng, model.images[0].T_cam_world, 0.4, 3.0, 6.0);
    for (int k = 0; k < 2; ++k) {
      SparseImage& image = model.images[k];
      const SparseCamera& camera = *model.FindCamera(image.camera_id);
      const Eigen::Vector3d p = image.T_cam_world * point.point_world;
      const double x = p.x() / p.z();
      const double y = p.y() / p.z();
      const double r2 = x * x + y * y;
      const Eigen::Vector4d& d = camera.radtan;
      const double radial = 1.0 + d(0) * r2 + d(1) * r2 * r2;
      const double xd = x * radial + 2.0 * d(2) * x * y + d(3) * (r2 + 2.0 * x * x);
      const double yd = y * radial + d(2) * (r2 + 2.0 * y * y) + 2.0 * d(3) * x * y;
      point.track.push_back({image.id, static_cast<std::uint32_t>(image.observations.size())});
      image.observations.push_back(
          {.uv_px = {camera.fx * xd + camera.cx, camera.fy * yd + camera.cy},
           .point_id = point.id});
    }
    model.points.push_back(point);
  }
  return model;
}

TEST(SparseModel, FindsCamerasAndImagesById) {
  const SparseModel model = MakeModel();
  ASSERT_NE(model.FindCamera(7), nullptr);
  EXPECT_EQ(model.FindCamera(7)->width, 752);
  EXPECT_EQ(model.FindCamera(1), nullptr);
  ASSERT_NE(model.FindImage(11), nullptr);
  EXPECT_EQ(model.FindImage(11)->name, "img1.png");
  EXPECT_EQ(model.FindImage(13), nullptr);
  EXPECT_EQ(model.NumRegistered(), 2);
  EXPECT_EQ(SparseModel().NumRegistered(), 0);
}

TEST(SparseModel, MeanReprojectionErrorIsZeroForExactObservations) {
  const SparseModel model = MakeModel();
  EXPECT_LT(model.MeanReprojectionErrorPx(), 1e-9);
  EXPECT_EQ(SparseModel().MeanReprojectionErrorPx(), 0.0);
}

TEST(SparseModel, MeanReprojectionErrorMeasuresPixelOffsets) {
  SparseModel model = MakeModel();
  // Shift every observation of image 11 by a 3-4-5 triangle: half the elements are 5 px off.
  for (SparseObservation& obs : model.images[1].observations) obs.uv_px += Eigen::Vector2d(3, 4);
  EXPECT_NEAR(model.MeanReprojectionErrorPx(), 2.5, 1e-9);
  // The distortion counts: dropping it from camera 7 moves the distorted observations.
  model.cameras[1].radtan.setZero();
  EXPECT_GT(std::abs(model.MeanReprojectionErrorPx() - 2.5), 0.5);
}

TEST(SparseModel, BrokenTrackIsABug) {
  SparseModel model = MakeModel();
  model.points[4].track[1].observation_index = 999;
  EXPECT_THAT([&] { model.MeanReprojectionErrorPx(); },
              ::testing::ThrowsMessage<std::logic_error>(::testing::HasSubstr("observation 999")));
  model = MakeModel();
  model.points[2].track[0].image_id = 55;
  EXPECT_THROW(model.MeanReprojectionErrorPx(), std::logic_error);
}

}  // namespace
}  // namespace mavis
