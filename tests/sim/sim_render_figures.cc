// Writes the figures of docs/sim_scenes.md: one frame of each built-in scene, a depth map, a
// fisheye frame and the texture kinds. Usage: sim_render_figures <output folder>.

#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/cameras/camera_factory.h"
#include "mavis/sim/camera_renderer.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/procedural_texture.h"
#include "mavis/sim/scene_generators.h"

namespace {

using namespace mavis;
using namespace mavis::sim;

// T_world_cam of a camera at `eye` looking at `target`, image x horizontal.
SE3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return SE3d(SO3d::FromMatrix(R), eye);
}

std::shared_ptr<const CameraModel> Camera(int w, int h, double f, const std::string& distortion,
                                          std::vector<double> k = {}) {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = distortion;
  p.intrinsics = {f, f, 0.5 * w - 0.5, 0.5 * h - 0.5};
  p.distortion = std::move(k);
  p.width = w;
  p.height = h;
  return CreateCamera(p);
}

void Write(const std::filesystem::path& path, const cv::Mat& image) {
  cv::imwrite(path.string(), image, {cv::IMWRITE_PNG_COMPRESSION, 9});
  std::printf("%s %dx%d %.0f KB\n", path.string().c_str(), image.cols, image.rows,
              std::filesystem::file_size(path) / 1024.0);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <output folder>\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  const int w = 400;
  const int h = 225;
  const auto camera = Camera(w, h, 0.6 * w, "none");
  struct View {
    std::string scene;
    Eigen::Vector3d eye, target;
  };
  const std::vector<View> views = {
      {"room", {-4.3, -3.3, 1.7}, {2.0, 1.5, 0.9}},
      {"floor", {-1.0, -3.0, 2.5}, {3.0, -3.5, 0.0}},
      {"arena", {-5.5, -2.5, 1.6}, {0.0, 0.0, 0.7}},
      {"structure", {-13.0, -13.0, 4.5}, {0.0, 0.0, 2.5}},
  };
  for (const View& v : views) {
    const Scene scene = MakeBuiltinScene(v.scene, {.seed = 1});
    std::string error;
    const auto renderer = GlRenderer::Create(scene, {}, &error);
    if (!renderer) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    CameraRenderer cam(renderer.get(), camera);
    const SE3d T_world_cam = LookAt(v.eye, v.target);
    const RenderedFrame f =
        cam.Render(T_world_cam, 0, {.grey = false, .colour = true, .depth = true});
    Write(out / ("sim_scene_" + v.scene + ".png"), f.colour);
    if (v.scene == "room") {
      cv::Mat depth8;
      f.depth.convertTo(depth8, CV_8U, 255.0 / 10.0);  // 0..10 m
      cv::Mat coloured;
      cv::applyColorMap(depth8, coloured, cv::COLORMAP_TURBO);
      coloured.setTo(cv::Scalar(0, 0, 0), f.depth == 0);
      Write(out / "sim_scene_room_depth.png", coloured);
      // The same view through an EuRoC-like radtan lens and a fisheye.
      CameraRenderer radtan(renderer.get(),
                            Camera(w, h, 0.5 * w, "radtan", {-0.28, 0.074, 0.0002, -0.0001}));
      Write(out / "sim_scene_room_radtan.png", radtan.Render(T_world_cam).grey);
      CameraRenderer fisheye(renderer.get(),
                             Camera(w, h, 0.33 * w, "equidistant", {0.01, -0.004, 0.002, 0.0}));
      Write(out / "sim_scene_room_fisheye.png", fisheye.Render(T_world_cam).grey);
      CameraRenderOptions blur;
      blur.exposure_time_s = 0.02;
      blur.motion_blur_samples = 8;
      blur.sensor.read_noise_sigma_dn = 2.0;
      blur.sensor.shot_noise_gain_dn = 0.3;
      blur.sensor.vignetting = VignettingModel::kCos4;
      CameraRenderer effects(renderer.get(), camera, blur);
      const auto moving = [&](Timestamp t) {
        return T_world_cam * SE3d(SO3d::RotY(1.0 * ToSeconds(t)), Eigen::Vector3d::Zero());
      };
      Write(out / "sim_scene_room_effects.png", effects.Render(moving, 0).grey);
    }
  }
  // The texture kinds, 1.5 m x 1.1 m of each at 256 texels per metre, shown at 104 x 78.
  std::vector<cv::Mat> tiles;
  for (TextureKind kind : AllTextureKinds()) {
    ProceduralTextureOptions o;
    o.kind = kind;
    o.width_px = 384;
    o.height_px = 288;
    o.texels_per_metre = 256;
    o.seed = 1;
    cv::Mat tile;
    cv::resize(BakeProceduralTexture(o), tile, cv::Size(104, 78), 0, 0, cv::INTER_AREA);
    cv::putText(tile, std::string(TextureKindName(kind)), {3, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
    cv::putText(tile, std::string(TextureKindName(kind)), {3, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    tiles.push_back(tile);
  }
  std::vector<cv::Mat> rows;
  for (size_t r = 0; r < 3; ++r) {
    cv::Mat row;
    cv::hconcat(std::vector<cv::Mat>(tiles.begin() + 3 * r, tiles.begin() + 3 * r + 3), row);
    rows.push_back(row);
  }
  cv::Mat mosaic;
  cv::vconcat(rows, mosaic);
  Write(out / "sim_textures.png", mosaic);
  return 0;
}
