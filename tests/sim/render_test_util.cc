#include "render_test_util.h"

#include <opencv2/core.hpp>

#include "mavis/cameras/camera_factory.h"
#include "mavis/sim/mesh_primitives.h"
#include "mavis/sim/scene_builder.h"

namespace mavis::sim::testing {

std::shared_ptr<const CameraModel> TestPinhole() {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = "none";
  p.intrinsics = {420.0, 415.0, 322.3, 241.7};
  p.width = 640;
  p.height = 480;
  return CreateCamera(p);
}

std::shared_ptr<const CameraModel> TestRadtan() {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = "radtan";
  p.intrinsics = {400.0, 398.0, 318.7, 243.1};
  p.distortion = {-0.28, 0.074, 0.0002, -0.0001};
  p.width = 640;
  p.height = 480;
  return CreateCamera(p);
}

std::shared_ptr<const CameraModel> TestEqui() {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = "equidistant";
  p.intrinsics = {300.0, 299.0, 321.2, 238.4};
  p.distortion = {0.01, -0.004, 0.002, -0.0005};
  p.width = 640;
  p.height = 480;
  return CreateCamera(p);
}

cv::Mat Checkerboard(int squares_x, int squares_y, int square_px) {
  cv::Mat board(squares_y * square_px, squares_x * square_px, CV_8UC1);
  for (int y = 0; y < board.rows; ++y) {
    for (int x = 0; x < board.cols; ++x) {
      board.at<std::uint8_t>(y, x) = ((x / square_px + y / square_px) % 2) ? 40 : 215;
    }
  }
  return board;
}

Scene QuadScene(const cv::Mat& texture, const Eigen::Vector2d& size_m, const SE3d& T_world_quad) {
  SceneBuilder b("quad");
  const int t = b.AddTexture(Texture{"texture", texture});
  const int m = b.AddMaterial("material", t);
  UvMapping uv;
  uv.texture_size_m = size_m;
  b.AddMesh("quad", MakeQuad(size_m, uv), m, T_world_quad);
  Scene scene = std::move(b).Build();
  scene.lighting.ambient_intensity = 1.0;
  scene.lighting.sun_intensity = 0.0;
  return scene;
}

Eigen::Vector3d QuadPoint(const Eigen::Vector2d& size_m, const SE3d& T_world_quad,
                          const Eigen::Vector2d& uv) {
  const Eigen::Vector3d p(uv.x() * size_m.x() - size_m.x() / 2,
                          size_m.y() / 2 - uv.y() * size_m.y(), 0.0);
  return T_world_quad * p;
}

SE3d LookingAlongX(const Eigen::Vector3d& position, double yaw, double pitch) {
  Eigen::Matrix3d R_world_cam;
  R_world_cam.col(0) = -Eigen::Vector3d::UnitY();  // camera x (right)
  R_world_cam.col(1) = -Eigen::Vector3d::UnitZ();  // camera y (down)
  R_world_cam.col(2) = Eigen::Vector3d::UnitX();   // camera z (forward)
  const SO3d R = SO3d::FromMatrix(R_world_cam) * SO3d::RotY(yaw) * SO3d::RotX(pitch);
  return SE3d(R, position);
}

}  // namespace mavis::sim::testing
