#pragma once

// Scenes, cameras and checks shared by the rendering tests and the rendering benchmark.

#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/scene.h"

namespace mavis::sim::testing {

// Creates `var` (std::unique_ptr<GlRenderer>) for `scene`, or skips the test with the reason
// when this machine cannot make an OpenGL context (no EGL / Mesa).
#define MAVIS_RENDERER_OR_SKIP(var, scene, options)                       \
  std::string var##_error;                                                \
  std::unique_ptr<::mavis::sim::GlRenderer> var =                         \
      ::mavis::sim::GlRenderer::Create((scene), (options), &var##_error); \
  if (!var) GTEST_SKIP() << "no OpenGL rendering on this machine: " << var##_error

// 640x480 cameras: an ideal pinhole, EuRoC-like radial-tangential and a mild fisheye.
std::shared_ptr<const CameraModel> TestPinhole();
std::shared_ptr<const CameraModel> TestRadtan();
std::shared_ptr<const CameraModel> TestEqui();

// A checkerboard texture: squares_x by squares_y squares of square_px texels (grey, 8 bit).
cv::Mat Checkerboard(int squares_x, int squares_y, int square_px);

// One textured quad of size_m (mesh frame: x right, y up, normal +z) at T_world_quad, the
// texture covering it exactly once. Lighting is ambient only (intensity 1).
Scene QuadScene(const cv::Mat& texture, const Eigen::Vector2d& size_m, const SE3d& T_world_quad);

// The world point of texture coordinates uv on that quad.
Eigen::Vector3d QuadPoint(const Eigen::Vector2d& size_m, const SE3d& T_world_quad,
                          const Eigen::Vector2d& uv);

// A camera pose looking along +x of the world from `position` (camera z = world x,
// camera y = -world z), then rotated by roll/pitch/yaw in the camera frame.
SE3d LookingAlongX(const Eigen::Vector3d& position, double yaw = 0.0, double pitch = 0.0);

}  // namespace mavis::sim::testing
