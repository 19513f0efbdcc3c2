#pragma once

// CameraRenderer: images of one camera (any CameraModel: pinhole, pinhole-radtan, pinhole-equi)
// rendered with a GlRenderer, with motion blur, rolling shutter and sensor effects.
//
// A distortion-free pinhole is rasterised directly at its own intrinsics. Any other model is
// rasterised as an ideal pinhole covering a slightly wider field at a higher resolution (the
// "virtual view", chosen once so that its pixels are at least `remap_oversample` times finer
// than the camera's everywhere), then remapped through the camera model: the lookup from each
// camera pixel to the virtual view is computed once with CameraModel::Unproject. Colour is
// interpolated bilinearly; depth is interpolated as 1/z (exact on planes) and taken from the
// nearest virtual pixel across depth edges.
//
// Timing: the frame time t_ns is the middle of the exposure (and of the readout with a rolling
// shutter). With exposure_time_s > 0 and motion_blur_samples = N > 1 the image is the average
// of N renders at t_ns + ((i + 0.5) / N - 0.5) * exposure_time_s. With line_delay_s > 0 row r
// is captured at t_ns + (r - (height - 1) / 2) * line_delay_s, approximated by
// rolling_shutter_bands bands of rows, each rendered at its middle row's time. Depth is z at
// t_ns (no blur), in metres along the optical axis (z_cam), 0 where nothing is seen.
//
// Deterministic: the same renderer, scene and inputs give byte-identical frames; noise depends
// on (seed, t_ns) only, auto-exposure on the sequence of frames.

#include <functional>
#include <memory>

#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/sensor_effects.h"

namespace mavis::sim {

struct CameraRenderOptions {
  // Virtual view for distorted models.
  double remap_oversample = 1.0;   // virtual pixels per camera pixel, at least, everywhere
  double max_half_fov_deg = 80.0;  // rays further off-axis are not rendered (black, depth 0)
  int max_virtual_size_px = 4096;  // cap on the virtual view's width and height

  double exposure_time_s = 0.0;  // motion blur window (0 = instantaneous)
  int motion_blur_samples = 1;   // renders averaged over the exposure
  double line_delay_s = 0.0;     // rolling shutter readout time per row (0 = global shutter)
  int rolling_shutter_bands = 16;

  SensorEffectsOptions sensor;

  void Check() const;
};

// What to produce.
struct RenderOutputs {
  bool grey = true;     // CV_8UC1
  bool colour = false;  // CV_8UC3, BGR (OpenCV order)
  bool depth = false;   // CV_32FC1 z-depth in metres
};

struct RenderedFrame {
  Timestamp t_ns = 0;
  cv::Mat grey;
  cv::Mat colour;
  cv::Mat depth;
  double gain = 1.0;  // the exposure gain the frame was rendered with
};

// T_world_cam at a time: the camera's trajectory during the exposure.
using CameraPoseFunction = std::function<SE3d(Timestamp t_ns)>;

class CameraRenderer {
 public:
  // `renderer` must outlive this object; several CameraRenderers may share one.
  CameraRenderer(GlRenderer* renderer, std::shared_ptr<const CameraModel> camera,
                 const CameraRenderOptions& options = {});

  // A camera standing still at T_world_cam.
  RenderedFrame Render(const SE3d& T_world_cam, Timestamp t_ns = 0,
                       const RenderOutputs& outputs = {});
  // A moving camera (motion blur, rolling shutter).
  RenderedFrame Render(const CameraPoseFunction& T_world_cam_at, Timestamp t_ns,
                       const RenderOutputs& outputs = {});

  const CameraModel& camera() const { return *camera_; }
  // True when images are remapped from a virtual pinhole view (distorted models).
  bool remaps() const { return remap_; }
  const PinholeView& virtual_view() const { return view_; }
  const CameraRenderOptions& options() const { return options_; }
  SensorEffects& sensor() { return sensor_; }

 private:
  void PlanVirtualView();
  // Renders one pass (one pose) into the output rows [row_begin, row_end).
  void RenderPass(const SE3d& T_world_cam, int row_begin, int row_end, RasterColour colour,
                  bool depth, double gain, cv::Mat* colour_out, cv::Mat* depth_out);

  GlRenderer* renderer_;
  std::shared_ptr<const CameraModel> camera_;
  CameraRenderOptions options_;
  SensorEffects sensor_;
  bool remap_ = false;
  PinholeView view_;
  cv::Mat map_x_, map_y_;         // CV_32FC1, camera pixel -> virtual pixel (-1 = invalid)
  cv::Mat map_fixed_, map_frac_;  // cv::convertMaps form, for fast colour remapping
  std::vector<int> virtual_row_min_, virtual_row_max_;  // virtual rows used by each camera row
  RasterImages raster_;
};

}  // namespace mavis::sim
