// Rendering checks against analytic answers: depth of planes, projection of corners, agreement
// with Embree, determinism, anti-aliasing, and each sensor effect.

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/sim/camera_renderer.h"
#include "mavis/sim/embree_ray_caster.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/mesh_primitives.h"
#include "mavis/sim/procedural_texture.h"
#include "mavis/sim/scene_builder.h"
#include "mavis/sim/scene_generators.h"
#include "render_test_util.h"

namespace mavis::sim {
namespace {

using testing::Checkerboard;
using testing::LookingAlongX;
using testing::QuadPoint;
using testing::QuadScene;

// A quad pose at `centre` whose front (+z of the quad) faces -x, upright (+y = world z).
SE3d FacingMinusX(const Eigen::Vector3d& centre, double tilt_rad = 0.0) {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = Eigen::Vector3d::UnitZ();
  R.col(2) = -Eigen::Vector3d::UnitX();
  return SE3d(SO3d::RotZ(tilt_rad) * SO3d::FromMatrix(R), centre);
}

std::vector<std::shared_ptr<const CameraModel>> AllTestCameras() {
  return {testing::TestPinhole(), testing::TestRadtan(), testing::TestEqui()};
}

TEST(GlRenderer, PlaneDepthEqualsAnalyticDepth) {
  const Eigen::Vector2d size(40.0, 40.0);
  // A plane 3 m ahead, turned 35 degrees about the vertical and tilted, so depth varies a lot.
  const SE3d T_world_plane =
      FacingMinusX({3.0, 0.2, 1.0}, 0.6) * SE3d(SO3d::RotX(0.3), Eigen::Vector3d::Zero());
  const Scene scene = QuadScene(Checkerboard(8, 8, 16), size, T_world_plane);
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  const SE3d T_world_cam = LookingAlongX({0.0, 0.0, 1.0}, 0.05, -0.04);
  const Eigen::Vector3d n_world = T_world_plane.rotation() * Eigen::Vector3d::UnitZ();
  const SE3d T_cam_world = T_world_cam.inverse();
  const Eigen::Vector3d n_cam = T_cam_world.rotation() * n_world;
  const double d_cam = n_cam.dot(T_cam_world * T_world_plane.translation());
  for (const auto& camera : AllTestCameras()) {
    CameraRenderer cam(renderer.get(), camera);
    const RenderedFrame frame = cam.Render(T_world_cam, 0, {.grey = false, .depth = true});
    double max_error = 0.0;
    int checked = 0;
    std::array<double, 4> worst{};
    for (int v = 0; v < camera->height(); v += 3) {
      for (int u = 0; u < camera->width(); u += 3) {
        Eigen::Vector3d ray;
        if (!camera->Unproject(Eigen::Vector2d(u, v), &ray)) continue;
        const double z = d_cam / n_cam.dot(ray);
        const float rendered = frame.depth.at<float>(v, u);
        // Skip the plane's outline (depth there may come from either side).
        bool inside = u > 0 && v > 0 && u + 1 < camera->width() && v + 1 < camera->height();
        for (int dv = -1; dv <= 1 && inside; ++dv) {
          for (int du = -1; du <= 1 && inside; ++du) {
            inside = frame.depth.at<float>(v + dv, u + du) > 0.0f;
          }
        }
        if (!inside) continue;
        if (std::abs(rendered - z) > max_error) {
          max_error = std::abs(rendered - z);
          worst = {double(u), double(v), rendered, z};
        }
        ++checked;
      }
    }
    EXPECT_GT(checked, 20000) << camera->model_name();
    EXPECT_LT(max_error, 1e-3) << camera->model_name() << ": depth error in metres at u "
                               << worst[0] << " v " << worst[1] << " rendered " << worst[2]
                               << " true " << worst[3];
    RecordProperty(camera->model_name() + "_max_depth_error_m", std::to_string(max_error));
  }
}

TEST(GlRenderer, CheckerCornersLandWhereTheCameraModelProjects) {
  const Eigen::Vector2d size(2.4, 1.8);  // 12 x 9 squares of 0.2 m
  const SE3d T_world_board = FacingMinusX({2.0, 0.1, 1.0}, 0.25);
  const Scene scene = QuadScene(Checkerboard(12, 9, 32), size, T_world_board);
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  const SE3d T_world_cam = LookingAlongX({0.0, 0.0, 1.0}, 0.03, 0.02);
  for (const auto& camera : AllTestCameras()) {
    CameraRenderer cam(renderer.get(), camera);
    const RenderedFrame frame = cam.Render(T_world_cam);
    std::vector<cv::Point2f> measured;
    std::vector<Eigen::Vector2d> predicted;
    for (int j = 1; j < 9; ++j) {
      for (int i = 1; i < 12; ++i) {
        const Eigen::Vector3d p = QuadPoint(size, T_world_board, {i / 12.0, j / 9.0});
        Eigen::Vector2d uv;
        if (!camera->Project(T_world_cam.inverse() * p, &uv) || !camera->InImage(uv, 12)) continue;
        predicted.push_back(uv);
        // Start one pixel off: cornerSubPix must find the corner, not keep the guess.
        measured.emplace_back(static_cast<float>(uv.x() + 0.7), static_cast<float>(uv.y() - 0.6));
      }
    }
    ASSERT_GT(predicted.size(), 60u) << camera->model_name();
    cv::cornerSubPix(frame.grey, measured, cv::Size(4, 4), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
    double max_error = 0.0;
    double sum = 0.0;
    for (size_t k = 0; k < predicted.size(); ++k) {
      const double e = (Eigen::Vector2d(measured[k].x, measured[k].y) - predicted[k]).norm();
      max_error = std::max(max_error, e);
      sum += e;
    }

    // cornerSubPix adds its own error on filtered, distorted edges (0.08 px at most on the ideal
    // pinhole, 0.22 on the fisheye); the dot test below checks the renderer to 0.1 px.
    EXPECT_LT(max_error, 0.25) << camera->model_name() << ": corner error in pixels";
    EXPECT_LT(sum / predicted.size(), 0.1) << camera->model_name() << ": mean corner error";
    RecordProperty(camera->model_name() + "_max_corner_error_px", std::to_string(max_error));
  }
}

// A grid of Gaussian dots (sigma 1.5 texels) centred on texel corners, on black.
cv::Mat DotGrid(int dots_x, int dots_y, int spacing_px) {
  cv::Mat grid(dots_y * spacing_px, dots_x * spacing_px, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < grid.rows; ++y) {
    for (int x = 0; x < grid.cols; ++x) {
      // Distance from the nearest dot centre, which sits on a texel corner (a multiple of
      // spacing_px in texel-edge coordinates).
      const double dx = std::remainder(x + 0.5, spacing_px);
      const double dy = std::remainder(y + 0.5, spacing_px);
      grid.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::lround(250.0 * std::exp(-(dx * dx + dy * dy) / 4.5)));
    }
  }
  return grid;
}

TEST(GlRenderer, DotCentresLandWhereTheCameraModelProjects) {
  const Eigen::Vector2d size(2.4, 1.8);  // dots every 0.2 m
  const SE3d T_world_board = FacingMinusX({2.0, 0.1, 1.0}, 0.25);
  const Scene scene = QuadScene(DotGrid(12, 9, 32), size, T_world_board);
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  const SE3d T_world_cam = LookingAlongX({0.0, 0.0, 1.0}, 0.03, 0.02);
  for (const auto& camera : AllTestCameras()) {
    CameraRenderer cam(renderer.get(), camera);
    const cv::Mat grey = cam.Render(T_world_cam).grey;
    double max_error = 0.0;
    int dots = 0;
    for (int j = 1; j < 9; ++j) {
      for (int i = 1; i < 12; ++i) {
        const Eigen::Vector3d p = QuadPoint(size, T_world_board, {i / 12.0, j / 9.0});
        Eigen::Vector2d uv;
        if (!camera->Project(T_world_cam.inverse() * p, &uv) || !camera->InImage(uv, 16)) continue;
        // Intensity centroid over ~7 sigma around the nearest pixel (a window off-centre by less
        // than half a pixel, where the tails are negligible); affine warps keep a blob's centroid.
        Eigen::Vector2d next;
        ASSERT_TRUE(camera->Project(
            T_world_cam.inverse() * QuadPoint(size, T_world_board, {(i + 1) / 12.0, j / 9.0}),
            &next));
        const int r = std::min(12, static_cast<int>(0.45 * (next - uv).norm()));
        const int u0 = static_cast<int>(std::lround(uv.x()));
        const int v0 = static_cast<int>(std::lround(uv.y()));
        if (u0 < r || v0 < r || u0 + r >= grey.cols || v0 + r >= grey.rows) continue;
        double sum = 0.0;
        Eigen::Vector2d moment = Eigen::Vector2d::Zero();
        for (int v = v0 - r; v <= v0 + r; ++v) {
          for (int u = u0 - r; u <= u0 + r; ++u) {
            const double w = grey.at<std::uint8_t>(v, u);
            sum += w;
            moment += w * Eigen::Vector2d(u, v);
          }
        }
        ASSERT_GT(sum, 1000.0);
        max_error = std::max(max_error, (moment / sum - uv).norm());
        ++dots;
      }
    }
    EXPECT_GT(dots, 60) << camera->model_name();
    EXPECT_LT(max_error, 0.1) << camera->model_name() << ": dot centre error in pixels";
    RecordProperty(camera->model_name() + "_max_dot_error_px", std::to_string(max_error));
  }
}

TEST(GlRenderer, DepthAgreesWithEmbree) {
  const Scene scene = MakeRoomScene({.seed = 3, .texel_scale = 0.1});
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  const EmbreeRayCaster caster(scene);
  const SE3d T_world_cam = LookingAlongX({-3.0, -1.0, 1.4}, 0.5, 0.1);
  for (const auto& camera : {testing::TestPinhole(), testing::TestRadtan()}) {
    CameraRenderer cam(renderer.get(), camera);
    const cv::Mat gl = cam.Render(T_world_cam, 0, {.grey = false, .depth = true}).depth;
    // Embree's depth and the mesh hit through every pixel centre.
    cv::Mat rays(gl.size(), CV_32FC1, cv::Scalar(0));
    cv::Mat mesh(gl.size(), CV_32SC1, cv::Scalar(-1));
    cv::Mat normal(gl.size(), CV_32FC3, cv::Scalar::all(0));
    for (int v = 0; v < gl.rows; ++v) {
      for (int u = 0; u < gl.cols; ++u) {
        Eigen::Vector3d ray;
        if (!camera->Unproject(Eigen::Vector2d(u, v), &ray)) continue;
        const auto hit = caster.Cast(T_world_cam.translation(),
                                     T_world_cam.rotation() * ray.normalized(), 100.0);
        if (!hit) continue;
        rays.at<float>(v, u) = static_cast<float>(hit->distance_m * ray.normalized().z());
        mesh.at<int>(v, u) = hit->mesh_index;
        normal.at<cv::Vec3f>(v, u) = cv::Vec3f(static_cast<float>(hit->normal_world.x()),
                                               static_cast<float>(hit->normal_world.y()),
                                               static_cast<float>(hit->normal_world.z()));
      }
    }
    int checked = 0;
    double max_error = 0.0;
    std::string worst;
    for (int v = 1; v + 1 < gl.rows; ++v) {
      for (int u = 1; u + 1 < gl.cols; ++u) {
        // Away from the outlines of meshes and faces, where a pixel centre may fall on either side
        // (the rasteriser's fill rule and Embree's watertight test may differ there).
        bool inside = mesh.at<int>(v, u) >= 0;
        for (int dv = -1; dv <= 1 && inside; ++dv) {
          for (int du = -1; du <= 1 && inside; ++du) {
            inside = mesh.at<int>(v + dv, u + du) == mesh.at<int>(v, u) &&
                     normal.at<cv::Vec3f>(v + dv, u + du).dot(normal.at<cv::Vec3f>(v, u)) > 0.999f;
          }
        }
        // And away from depth steps inside a mesh (a table's legs in front of its top)
        const float d = rays.at<float>(v, u);
        // and creases, where interpolating between virtual pixels bends the depth by a
        // millimetre or two.
        if (std::abs(rays.at<float>(v, u - 1) - 2 * d + rays.at<float>(v, u + 1)) > 2e-4 * d ||
            std::abs(rays.at<float>(v - 1, u) - 2 * d + rays.at<float>(v + 1, u)) > 2e-4 * d) {
          continue;
        }
        if (!inside) continue;
        if (std::abs(gl.at<float>(v, u) - rays.at<float>(v, u)) > max_error) {
          max_error = std::abs(gl.at<float>(v, u) - rays.at<float>(v, u));
          worst = fmt::format("u {} v {} gl {} embree {} mesh {}", u, v, gl.at<float>(v, u),
                              rays.at<float>(v, u), scene.meshes[mesh.at<int>(v, u)].name);
        }
        ++checked;
      }
    }
    EXPECT_GT(checked, 150000) << camera->model_name();
    EXPECT_LT(max_error, 1e-3) << camera->model_name() << " " << worst;
    RecordProperty(camera->model_name() + "_max_depth_difference_m", std::to_string(max_error));
  }
}

TEST(GlRenderer, SameInputsGiveByteIdenticalImages) {
  const Scene scene = MakeRoomScene({.seed = 5, .texel_scale = 0.1});
  MAVIS_RENDERER_OR_SKIP(a, scene, GlRendererOptions{});
  MAVIS_RENDERER_OR_SKIP(b, scene, GlRendererOptions{});
  CameraRenderOptions options;
  options.sensor.read_noise_sigma_dn = 2.0;
  options.sensor.shot_noise_gain_dn = 0.3;
  options.sensor.seed = 11;
  const SE3d T_world_cam = LookingAlongX({-2.0, 0.5, 1.5}, -0.3, 0.1);
  CameraRenderer ca(a.get(), testing::TestRadtan(), options);
  CameraRenderer cb(b.get(), testing::TestRadtan(), options);
  const RenderOutputs all{.grey = true, .colour = true, .depth = true};
  const RenderedFrame fa = ca.Render(T_world_cam, 1000, all);
  ca.Render(LookingAlongX({0, 0, 1}), 2000);  // history must not matter
  const RenderedFrame fa2 = ca.Render(T_world_cam, 1000, all);
  const RenderedFrame fb = cb.Render(T_world_cam, 1000, all);
  for (const RenderedFrame* f : {&fa2, &fb}) {
    EXPECT_EQ(cv::norm(fa.grey, f->grey, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(fa.colour, f->colour, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(fa.depth, f->depth, cv::NORM_INF), 0.0);
  }
  options.sensor.seed = 12;
  CameraRenderer other_seed(a.get(), testing::TestRadtan(), options);
  EXPECT_GT(cv::norm(fa.grey, other_seed.Render(T_world_cam, 1000).grey, cv::NORM_L1), 0.0);
}

// Mean absolute difference between `b` and `a` shifted right by shift_px (what b should be).
double ShiftResidual(const cv::Mat& a, const cv::Mat& b, double shift_px, const cv::Rect& roi) {
  cv::Mat shifted;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, shift_px, 0, 1, 0);
  cv::warpAffine(a, shifted, M, a.size(), cv::INTER_LINEAR);
  cv::Mat diff;
  cv::absdiff(shifted(roi), b(roi), diff);
  return cv::mean(diff)[0];
}

TEST(GlRenderer, DistantTextureDoesNotShimmer) {
  // A far, grazing floor of fine noise: many texels per pixel, where point sampling aliases.
  SceneBuilder builder("floor");
  ProceduralTextureOptions t;
  t.kind = TextureKind::kAsphalt;
  t.width_px = 1024;
  t.height_px = 1024;
  t.texels_per_metre = 512;
  const int material = builder.AddTexturedMaterial("asphalt", t);
  builder.AddMesh("floor", MakeQuad({200, 200}, {.texture_size_m = {2, 2}}), material, SE3d());
  const Scene scene = std::move(builder).Build();
  const SE3d T_world_cam = LookingAlongX({0, 0, 1.5}, 0.0, -0.25);
  const cv::Rect far_floor(40, 300, 560, 100);
  double residual[2] = {0, 0};
  for (const bool mipmaps : {true, false}) {
    GlRendererOptions options;
    options.mipmaps = mipmaps;
    MAVIS_RENDERER_OR_SKIP(renderer, scene, options);
    RasterRequest request;
    request.view = PinholeView{400, 400, 319.5, 239.5, 640, 480};
    request.T_world_cam = T_world_cam;
    RasterImages a;
    RasterImages b;
    renderer->Rasterise(request, &a);
    request.view.cu += 0.25;  // the image moves right by a quarter pixel
    renderer->Rasterise(request, &b);
    residual[mipmaps ? 0 : 1] = ShiftResidual(a.grey, b.grey, 0.25, far_floor);
  }
  EXPECT_LT(residual[0], 1.5)
      << "mip-mapped texture changes more than a quarter-pixel shift explains";
  // The check can tell: without mip-maps the same shift makes the texture sparkle.
  EXPECT_GT(residual[1], 3.0 * residual[0]);
}

TEST(GlRenderer, MovingMeshFollowsItsPose) {
  Scene scene = MakeArenaScene({.seed = 2, .texel_scale = 0.1});
  int target = -1;
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    if (scene.meshes[i].name == "target") target = static_cast<int>(i);
  }
  ASSERT_GE(target, 0);
  ASSERT_TRUE(scene.meshes[target].moving);
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  EmbreeRayCaster caster(scene);
  CameraRenderer cam(renderer.get(), testing::TestPinhole());
  const SE3d T_world_cam = LookingAlongX({-2.5, 0.0, 0.6});
  const auto centre_depth = [&] {
    return cam.Render(T_world_cam, 0, {.grey = false, .depth = true}).depth.at<float>(242, 322);
  };
  // Target radius 0.3 m at x = 0: the surface facing the camera is 2.2 m away.
  EXPECT_NEAR(centre_depth(), 2.2, 0.01);
  scene.meshes[target].T_world_mesh = SE3d(SO3d(), Eigen::Vector3d(-1.0, 0.0, 0.6));
  renderer->UpdateMovingMeshes(scene);
  caster.UpdateMovingMeshes(scene);
  EXPECT_NEAR(centre_depth(), 1.2, 0.01);
  const auto hit = caster.Cast(T_world_cam.translation(), Eigen::Vector3d::UnitX(), 100.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->mesh_index, target);
  EXPECT_NEAR(hit->distance_m, 1.2, 1e-4);
}

Scene PlainWall() {
  ProceduralTextureOptions t;
  t.kind = TextureKind::kPlain;
  t.width_px = 64;
  t.height_px = 64;
  t.texels_per_metre = 4;
  cv::Mat grey;
  cv::cvtColor(BakeProceduralTexture(t), grey, cv::COLOR_BGR2GRAY);
  grey.setTo(200);
  return QuadScene(grey, {50, 50}, FacingMinusX({2.0, 0.0, 1.0}));
}

TEST(GlRenderer, ReadAndShotNoiseHaveTheRequestedSigma) {
  const Scene scene = PlainWall();
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  const SE3d T_world_cam = LookingAlongX({0, 0, 1.0});
  CameraRenderer clean(renderer.get(), testing::TestPinhole());
  CameraRenderOptions options;
  options.sensor.read_noise_sigma_dn = 3.0;
  options.sensor.shot_noise_gain_dn = 0.2;
  CameraRenderer noisy(renderer.get(), testing::TestPinhole(), options);
  const cv::Mat a = clean.Render(T_world_cam).grey;
  const cv::Mat b = noisy.Render(T_world_cam).grey;
  cv::Mat diff;
  cv::subtract(b, a, diff, cv::noArray(), CV_32F);
  cv::Scalar mean;
  cv::Scalar sigma;
  cv::meanStdDev(diff, mean, sigma);
  const double level = cv::mean(a)[0];
  const double expected = std::sqrt(3.0 * 3.0 + 0.2 * level);
  EXPECT_NEAR(mean[0], 0.0, 0.05);
  EXPECT_NEAR(sigma[0], expected, 0.04 * expected) << "level " << level;
}

TEST(GlRenderer, Cos4VignettingDarkensTheCorners) {
  const Scene scene = PlainWall();
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  CameraRenderOptions options;
  options.sensor.vignetting = VignettingModel::kCos4;
  const auto camera = testing::TestPinhole();
  CameraRenderer clean(renderer.get(), camera);
  CameraRenderer vignetted(renderer.get(), camera, options);
  const SE3d T_world_cam = LookingAlongX({0, 0, 1.0});
  const cv::Mat a = clean.Render(T_world_cam).grey;
  const cv::Mat b = vignetted.Render(T_world_cam).grey;
  Eigen::Vector3d ray;
  ASSERT_TRUE(camera->Unproject({5, 5}, &ray));
  const double cos_theta = 1.0 / ray.norm();
  EXPECT_NEAR(b.at<std::uint8_t>(5, 5), a.at<std::uint8_t>(5, 5) * std::pow(cos_theta, 4), 1.0);
  EXPECT_NEAR(b.at<std::uint8_t>(242, 322), a.at<std::uint8_t>(242, 322), 1.0);
}

TEST(GlRenderer, AutoExposureReachesTheTargetBrightness) {
  Scene scene = PlainWall();
  scene.lighting.ambient_intensity = 0.15;  // a dark scene
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  CameraRenderOptions options;
  options.sensor.auto_exposure = true;
  options.sensor.target_mean_dn = 120.0;
  options.sensor.exposure_time_constant_s = 0.1;
  CameraRenderer cam(renderer.get(), testing::TestPinhole(), options);
  const SE3d T_world_cam = LookingAlongX({0, 0, 1.0});
  const double first = cv::mean(cam.Render(T_world_cam, 0).grey)[0];
  double mean = first;
  for (int k = 1; k <= 30; ++k) mean = cv::mean(cam.Render(T_world_cam, k * 50'000'000).grey)[0];
  EXPECT_LT(first, 40.0);
  EXPECT_NEAR(mean, 120.0, 3.0);
  EXPECT_GT(cam.sensor().gain(), 3.0);
}

// The trajectory of a camera sliding sideways at 2 m/s.
CameraPoseFunction Sliding(const SE3d& T_world_cam0) {
  return [T_world_cam0](Timestamp t_ns) {
    return SE3d(T_world_cam0.rotation(),
                T_world_cam0.translation() + Eigen::Vector3d(0, 2.0 * ToSeconds(t_ns), 0));
  };
}

// Mean squared horizontal gradient: blur spreads edges, which lowers it (unlike the mean
// absolute gradient, which blur keeps).
double Sharpness(const cv::Mat& grey) {
  cv::Mat gx;
  cv::Sobel(grey, gx, CV_32F, 1, 0);
  return cv::mean(gx.mul(gx))[0];
}

TEST(GlRenderer, MotionBlurAveragesTheExposure) {
  const Eigen::Vector2d size(2.4, 1.8);
  const Scene scene = QuadScene(Checkerboard(12, 9, 32), size, FacingMinusX({2.0, 0.0, 1.0}));
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  const SE3d T_world_cam0 = LookingAlongX({0, 0, 1.0});
  CameraRenderOptions options;
  options.exposure_time_s = 0.01;  // 2 cm of motion, ~4 px at 2 m
  options.motion_blur_samples = 8;
  CameraRenderer sharp(renderer.get(), testing::TestPinhole());
  CameraRenderer blurred(renderer.get(), testing::TestPinhole(), options);
  const Timestamp t = 100'000'000;
  const cv::Mat a = sharp.Render(Sliding(T_world_cam0), t).grey;
  const cv::Mat b = blurred.Render(Sliding(T_world_cam0), t).grey;
  EXPECT_LT(Sharpness(b), 0.7 * Sharpness(a));
  // Standing still, blur changes nothing.
  const cv::Mat still = blurred.Render(T_world_cam0, t).grey;
  EXPECT_LE(cv::norm(still, sharp.Render(T_world_cam0, t).grey, cv::NORM_INF), 1.0);
  // Depth is taken at the frame time, not blurred.
  const cv::Mat depth_blurred =
      blurred.Render(Sliding(T_world_cam0), t, {.grey = false, .depth = true}).depth;
  const cv::Mat depth_sharp =
      sharp.Render(Sliding(T_world_cam0), t, {.grey = false, .depth = true}).depth;
  EXPECT_EQ(cv::norm(depth_blurred, depth_sharp, cv::NORM_INF), 0.0);
}

TEST(GlRenderer, RollingShutterRendersEachBandAtItsRowTime) {
  const Eigen::Vector2d size(2.4, 1.8);
  const Scene scene = QuadScene(Checkerboard(12, 9, 32), size, FacingMinusX({2.0, 0.0, 1.0}));
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  const SE3d T_world_cam0 = LookingAlongX({0, 0, 1.0});
  CameraRenderOptions options;
  options.line_delay_s = 30e-6;
  options.rolling_shutter_bands = 8;
  CameraRenderer rolling(renderer.get(), testing::TestPinhole(), options);
  CameraRenderer global(renderer.get(), testing::TestPinhole());
  const Timestamp t = 50'000'000;
  const cv::Mat rs = rolling.Render(Sliding(T_world_cam0), t).grey;
  // Band 0 covers rows 0..59, its middle row 29.5 is read (29.5 - 239.5) * 30 us before t.
  const Timestamp band0 = t + FromSeconds((29.5 - 239.5) * 30e-6);
  const cv::Mat g0 = global.Render(Sliding(T_world_cam0), band0).grey;
  EXPECT_EQ(cv::norm(rs.rowRange(0, 60), g0.rowRange(0, 60), cv::NORM_INF), 0.0);
  const cv::Mat g_mid = global.Render(Sliding(T_world_cam0), t).grey;
  EXPECT_GT(cv::norm(rs.rowRange(0, 60), g_mid.rowRange(0, 60), cv::NORM_L1), 0.0);
}

TEST(GlRenderer, SunShadowsDarkenTheGroundBehindABox) {
  SceneBuilder b("shadow");
  const int grey = b.AddMaterial("grey", -1, {0.8f, 0.8f, 0.8f});
  b.AddMesh("ground", MakeQuad({20, 20}), grey, SE3d());
  b.AddMesh("box", MakeBox({1, 1, 2}), grey, SE3d(SO3d(), Eigen::Vector3d(0, 0, 1)));
  Scene scene = std::move(b).Build();
  scene.lighting.sun_direction_world = Eigen::Vector3d(1, 0, 1).normalized();  // shadow at -x
  scene.lighting.sun_intensity = 0.6;
  scene.lighting.ambient_intensity = 0.3;
  scene.lighting.shadows = true;
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  // Looking straight down from 8 m.
  const SE3d T_world_cam(SO3d::RotX(std::numbers::pi), Eigen::Vector3d(0, 0, 8));
  RasterRequest request;
  request.view = PinholeView{400, 400, 319.5, 239.5, 640, 480};
  request.T_world_cam = T_world_cam;
  RasterImages images;
  renderer->Rasterise(request, &images);
  // World (x, y, 0) seen from above: u = 319.5 + 50 x, v = 239.5 - 50 y (camera y = -world y).
  const auto at = [&](double x, double y) {
    return images.grey.at<std::uint8_t>(static_cast<int>(239.5 - 50 * y),
                                        static_cast<int>(319.5 + 50 * x));
  };
  const double lit = 255 * 0.8 * (0.3 + 0.6 * std::sqrt(0.5));
  const double shadowed = 255 * 0.8 * 0.3;
  EXPECT_NEAR(at(-1.5, 0.0), shadowed, 2.0);
  EXPECT_NEAR(at(1.5, 0.0), lit, 2.0);
  EXPECT_NEAR(at(-1.5, 2.0), lit, 2.0);
}

TEST(GlRenderer, GreyAndColourAgree) {
  const Scene scene = MakeRoomScene({.seed = 1, .texel_scale = 0.1});
  MAVIS_RENDERER_OR_SKIP(renderer, scene, GlRendererOptions{});
  CameraRenderer cam(renderer.get(), testing::TestPinhole());
  const SE3d T_world_cam = LookingAlongX({-3, 0, 1.5}, 0.2);
  const RenderedFrame both = cam.Render(T_world_cam, 0, {.grey = true, .colour = true});
  const RenderedFrame grey = cam.Render(T_world_cam, 0, {.grey = true});
  ASSERT_EQ(both.colour.type(), CV_8UC3);
  EXPECT_LE(cv::norm(both.grey, grey.grey, cv::NORM_INF), 2.0);
  EXPECT_GT(cv::norm(both.colour, cv::NORM_L1), 0.0);
}

}  // namespace
}  // namespace mavis::sim
