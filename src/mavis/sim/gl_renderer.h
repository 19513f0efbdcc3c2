#pragma once

// GlRenderer: rasterises a Scene into ideal pinhole views with OpenGL (core profile, surfaceless
// EGL, offscreen framebuffers): colour or grey images and inverse z-depth. It is the fast
// inner loop of the camera simulation; CameraRenderer (camera_renderer.h) turns its pinhole
// views into images of any CameraModel, with distortion, motion blur, rolling shutter and sensor
// effects.
//
// The scene is uploaded once. Static meshes are baked into world coordinates, batched per
// material; meshes marked `moving` keep their own buffers and take a new T_world_mesh through
// SetMeshPose / UpdateMovingMeshes. Textures are mip-mapped and sampled trilinearly with
// anisotropic filtering where the driver has it: this is the anti-aliasing (no texture shimmer
// when the camera moves). Shading: colour = texture * albedo * (ambient + sun * max(0, n.l) *
// shadow) * gain, on texture values as stored (no sRGB linearisation), with the sun's shadow
// from a shadow map when Lighting::shadows is set. Surfaces are lit from the side the camera
// sees (two-sided), so mesh winding does not matter for images.
//
// Pixels follow camera_model.h (pixel (0, 0) is centred at u = v = 0, rows down); camera frame
// x right, y down, z forward. Output rows are image rows, top first. Deterministic: the same
// inputs give byte-identical images (Mesa llvmpipe, whatever its thread count).
//
// A GlRenderer owns its OpenGL context: use it from one thread at a time.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/geometry/se3.h"
#include "mavis/sim/scene.h"

namespace mavis::sim {

namespace internal {
class EglContext;
struct GlScene;
}  // namespace internal

struct GlRendererOptions {
  // Texture anisotropic filtering (1 = trilinear only). Trilinear already removes shimmer;
  // 8x sharpens grazing views but costs ~4.5x frame time on llvmpipe (nothing on a GPU).
  int max_anisotropy = 1;
  bool mipmaps = true;       // false: bilinear without mip-maps (aliases; for comparisons only)
  int shadow_map_px = 2048;  // side of the sun's shadow map (Lighting::shadows)
  double near_m = 0.03;      // clipping planes of every view
  double far_m = 500.0;
  // Colour where no geometry is seen (linear RGB in [0, 1]); depth there is 0.
  Eigen::Vector3f background = Eigen::Vector3f(0.62f, 0.70f, 0.80f);

  void Check() const;
};

// An ideal pinhole: u = fu x/z + cu, v = fv y/z + cv, image width x height pixels.
struct PinholeView {
  double fu = 0.0;
  double fv = 0.0;
  double cu = 0.0;
  double cv = 0.0;
  int width = 0;
  int height = 0;
};

enum class RasterColour { kNone, kGrey, kRgb };

struct RasterRequest {
  PinholeView view;
  SE3d T_world_cam;
  RasterColour colour = RasterColour::kGrey;
  bool inverse_depth = false;  // also fill RasterImages::inverse_depth
  double gain = 1.0;           // exposure: multiplies the shaded colour before quantisation
  // Only rows [row_begin, row_end) are drawn and read back (rolling-shutter bands); row_end < 0
  // means the whole height. Other rows of the outputs are left as they were.
  int row_begin = 0;
  int row_end = -1;
};

// Outputs of Rasterise, sized view.height x view.width (allocated on first use).
struct RasterImages {
  cv::Mat grey;           // CV_8UC1, for RasterColour::kGrey
  cv::Mat rgb;            // CV_8UC3 in RGB order (not OpenCV's BGR), for RasterColour::kRgb
  cv::Mat inverse_depth;  // CV_32FC1, 1 / z_cam in 1/m, 0 where nothing is seen
};

class GlRenderer {
 public:
  // Uploads `scene`. Returns null, with the reason in *error when not null, when no OpenGL
  // context can be created (no EGL or Mesa on this machine). Throws InvalidOptions for bad
  // options.
  static std::unique_ptr<GlRenderer> Create(const Scene& scene,
                                            const GlRendererOptions& options = {},
                                            std::string* error = nullptr);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  // Moves a mesh that was marked `moving` when the scene was uploaded (MAVIS_CHECK otherwise).
  void SetMeshPose(int mesh_index, const SE3d& T_world_mesh);
  // Takes T_world_mesh of every moving mesh of `scene` (the scene that was uploaded, possibly
  // with the moving meshes' poses changed).
  void UpdateMovingMeshes(const Scene& scene);

  void Rasterise(const RasterRequest& request, RasterImages* images);

  const GlRendererOptions& options() const { return options_; }
  // "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6".
  std::string description() const;
  int num_meshes() const { return num_meshes_; }

 private:
  GlRenderer(const GlRendererOptions& options, std::unique_ptr<internal::EglContext> context);
  void Upload(const Scene& scene);
  void RenderShadowMap();

  GlRendererOptions options_;
  std::unique_ptr<internal::EglContext> context_;
  std::unique_ptr<internal::GlScene> gl_;
  int num_meshes_ = 0;
};

}  // namespace mavis::sim
