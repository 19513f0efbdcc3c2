#include "mavis/sim/camera_renderer.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::sim {
namespace {

constexpr int kVirtualMarginPx = 2;

bool IsDistortionFree(const CameraModel& camera) {
  if (camera.model_name() == "pinhole") return true;
  if (camera.model_name() != "pinhole-radtan") return false;
  const CameraParameters p = camera.parameters();
  return std::all_of(p.distortion.begin(), p.distortion.end(), [](double d) { return d == 0.0; });
}

// 1/z -> z, 0 stays 0 (nothing seen).
void InverseToDepth(const cv::Mat& inverse, int row_begin, int row_end, cv::Mat* depth) {
  for (int v = row_begin; v < row_end; ++v) {
    const float* in = inverse.ptr<float>(v);
    float* out = depth->ptr<float>(v);
    for (int u = 0; u < inverse.cols; ++u) out[u] = in[u] > 0.0f ? 1.0f / in[u] : 0.0f;
  }
}

// True when 1/z is affine (one plane) over the 4 x 4 virtual pixels around cell (x0, y0): the
// second differences along every row and column vanish, up to float rounding. Planes seen at
// grazing angles change 1/z by large ratios from pixel to pixel, but stay affine.
bool AffineAround(const cv::Mat& inverse, int x0, int y0) {
  if (x0 < 1 || y0 < 1 || x0 + 2 >= inverse.cols || y0 + 2 >= inverse.rows) return false;
  float v[4][4];
  float scale = 0.0f;
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      v[j][i] = inverse.at<float>(y0 - 1 + j, x0 - 1 + i);
      if (v[j][i] <= 0.0f) return false;
      scale = std::max(scale, v[j][i]);
    }
  }
  const float tolerance = 1e-4f * scale;
  for (int k = 0; k < 4; ++k) {
    for (int m = 0; m < 2; ++m) {
      if (std::abs(v[k][m] - 2 * v[k][m + 1] + v[k][m + 2]) > tolerance) return false;
      if (std::abs(v[m][k] - 2 * v[m + 1][k] + v[m + 2][k]) > tolerance) return false;
    }
  }
  return true;
}

// Bilinear in 1/z (exact on planes) where the neighbours lie on one surface: within 1 %, or on
// one plane. Across depth edges the nearest virtual pixel, so no depth between two surfaces is
// invented.
void RemapDepth(const cv::Mat& inverse, const cv::Mat& map_x, const cv::Mat& map_y, int row_begin,
                int row_end, cv::Mat* depth) {
  const int w = inverse.cols;
  const int h = inverse.rows;
  for (int v = row_begin; v < row_end; ++v) {
    const float* mx = map_x.ptr<float>(v);
    const float* my = map_y.ptr<float>(v);
    float* out = depth->ptr<float>(v);
    for (int u = 0; u < map_x.cols; ++u) {
      out[u] = 0.0f;
      if (mx[u] < 0.0f) continue;
      const int x0 = std::min(static_cast<int>(mx[u]), w - 2);
      const int y0 = std::min(static_cast<int>(my[u]), h - 2);
      const float fx = mx[u] - x0;
      const float fy = my[u] - y0;
      const float a = inverse.at<float>(y0, x0);
      const float b = inverse.at<float>(y0, x0 + 1);
      const float c = inverse.at<float>(y0 + 1, x0);
      const float d = inverse.at<float>(y0 + 1, x0 + 1);
      const float lo = std::min({a, b, c, d});
      const float hi = std::max({a, b, c, d});
      float value;
      if (lo > 0.0f && (hi <= 1.01f * lo || AffineAround(inverse, x0, y0))) {
        value = (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
      } else {
        value = inverse.at<float>(y0 + (fy >= 0.5f ? 1 : 0), x0 + (fx >= 0.5f ? 1 : 0));
      }
      out[u] = value > 0.0f ? 1.0f / value : 0.0f;
    }
  }
}

}  // namespace

void CameraRenderOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(remap_oversample, 0.5);
  MAVIS_CHECK_OPTION_LE(remap_oversample, 4.0);
  MAVIS_CHECK_OPTION_GT(max_half_fov_deg, 1.0);
  MAVIS_CHECK_OPTION_LT(max_half_fov_deg, 89.0);
  MAVIS_CHECK_OPTION_GE(max_virtual_size_px, 64);
  MAVIS_CHECK_OPTION_LE(max_virtual_size_px, 16384);
  MAVIS_CHECK_OPTION_GE(exposure_time_s, 0.0);
  MAVIS_CHECK_OPTION_GE(motion_blur_samples, 1);
  MAVIS_CHECK_OPTION_LE(motion_blur_samples, 256);
  MAVIS_CHECK_OPTION_GE(line_delay_s, 0.0);
  MAVIS_CHECK_OPTION_GE(rolling_shutter_bands, 1);
  sensor.Check();
}

CameraRenderer::CameraRenderer(GlRenderer* renderer, std::shared_ptr<const CameraModel> camera,
                               const CameraRenderOptions& options)
    : renderer_(renderer),
      camera_(std::move(camera)),
      options_(options),
      sensor_((options.Check(), options.sensor), *camera_) {
  MAVIS_CHECK(renderer_ != nullptr && camera_ != nullptr);
  PlanVirtualView();
}

void CameraRenderer::PlanVirtualView() {
  const int w = camera_->width();
  const int h = camera_->height();
  const CameraParameters p = camera_->parameters();
  MAVIS_CHECK(p.intrinsics.size() >= 4, "camera has {} intrinsics", p.intrinsics.size());
  if (IsDistortionFree(*camera_)) {
    view_ = PinholeView{p.intrinsics[0], p.intrinsics[1], p.intrinsics[2], p.intrinsics[3], w, h};
    remap_ = false;
    return;
  }
  remap_ = true;
  // Rays of every camera pixel on the plane z = 1.
  const double max_tan = std::tan(options_.max_half_fov_deg * std::numbers::pi / 180.0);
  cv::Mat rays(h, w, CV_64FC2);
  cv::Mat valid(h, w, CV_8UC1, cv::Scalar(0));
  double x_min = 1e9, x_max = -1e9, y_min = 1e9, y_max = -1e9;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      Eigen::Vector3d ray;
      if (!camera_->Unproject(Eigen::Vector2d(u, v), &ray)) continue;
      if (std::hypot(ray.x(), ray.y()) > max_tan) continue;
      rays.at<cv::Vec2d>(v, u) = cv::Vec2d(ray.x(), ray.y());
      valid.at<std::uint8_t>(v, u) = 1;
      x_min = std::min(x_min, ray.x());
      x_max = std::max(x_max, ray.x());
      y_min = std::min(y_min, ray.y());
      y_max = std::max(y_max, ray.y());
    }
  }
  MAVIS_CHECK(x_max > x_min && y_max > y_min, "camera {} has no valid pixel",
              camera_->model_name());
  // The finest spacing of camera pixels on the z = 1 plane sets the virtual focal lengths.
  double min_du = 1e9;
  double min_dv = 1e9;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!valid.at<std::uint8_t>(v, u)) continue;
      const cv::Vec2d r = rays.at<cv::Vec2d>(v, u);
      if (u + 1 < w && valid.at<std::uint8_t>(v, u + 1)) {
        min_du = std::min(min_du, cv::norm(rays.at<cv::Vec2d>(v, u + 1) - r));
      }
      if (v + 1 < h && valid.at<std::uint8_t>(v + 1, u)) {
        min_dv = std::min(min_dv, cv::norm(rays.at<cv::Vec2d>(v + 1, u) - r));
      }
    }
  }
  double fu = options_.remap_oversample / min_du;
  double fv = options_.remap_oversample / min_dv;
  const int max_inner = options_.max_virtual_size_px - 2 * kVirtualMarginPx - 2;
  fu = std::min(fu, max_inner / (x_max - x_min));
  fv = std::min(fv, max_inner / (y_max - y_min));
  view_.fu = fu;
  view_.fv = fv;
  view_.cu = kVirtualMarginPx - x_min * fu;
  view_.cv = kVirtualMarginPx - y_min * fv;
  view_.width = static_cast<int>(std::ceil((x_max - x_min) * fu)) + 2 * kVirtualMarginPx + 2;
  view_.height = static_cast<int>(std::ceil((y_max - y_min) * fv)) + 2 * kVirtualMarginPx + 2;

  map_x_.create(h, w, CV_32FC1);
  map_y_.create(h, w, CV_32FC1);
  virtual_row_min_.assign(h, INT_MAX);
  virtual_row_max_.assign(h, -1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!valid.at<std::uint8_t>(v, u)) {
        map_x_.at<float>(v, u) = -1.0f;
        map_y_.at<float>(v, u) = -1.0f;
        continue;
      }
      const cv::Vec2d r = rays.at<cv::Vec2d>(v, u);
      const double x = fu * r[0] + view_.cu;
      const double y = fv * r[1] + view_.cv;
      map_x_.at<float>(v, u) = static_cast<float>(x);
      map_y_.at<float>(v, u) = static_cast<float>(y);
      virtual_row_min_[v] = std::min(virtual_row_min_[v], static_cast<int>(std::floor(y)));
      virtual_row_max_[v] = std::max(virtual_row_max_[v], static_cast<int>(std::floor(y)) + 1);
    }
  }
  cv::convertMaps(map_x_, map_y_, map_fixed_, map_frac_, CV_16SC2);
}

void CameraRenderer::RenderPass(const SE3d& T_world_cam, int row_begin, int row_end,
                                RasterColour colour, bool depth, double gain, cv::Mat* colour_out,
                                cv::Mat* depth_out) {
  RasterRequest request;
  request.view = view_;
  request.T_world_cam = T_world_cam;
  request.colour = colour;
  request.inverse_depth = depth;
  request.gain = gain;
  const bool rgb = colour == RasterColour::kRgb;
  if (!remap_) {
    request.row_begin = row_begin;
    request.row_end = row_end;
    renderer_->Rasterise(request, &raster_);
    if (colour != RasterColour::kNone) {
      const cv::Mat& src = rgb ? raster_.rgb : raster_.grey;
      src.rowRange(row_begin, row_end).copyTo(colour_out->rowRange(row_begin, row_end));
    }
    if (depth) InverseToDepth(raster_.inverse_depth, row_begin, row_end, depth_out);
    return;
  }
  int vmin = INT_MAX;
  int vmax = -1;
  for (int r = row_begin; r < row_end; ++r) {
    vmin = std::min(vmin, virtual_row_min_[r]);
    vmax = std::max(vmax, virtual_row_max_[r]);
  }
  if (vmax < vmin) {  // no valid pixel in these rows
    if (colour != RasterColour::kNone) colour_out->rowRange(row_begin, row_end).setTo(0);
    if (depth) depth_out->rowRange(row_begin, row_end).setTo(0);
    return;
  }
  request.row_begin = vmin;
  request.row_end = vmax + 1;
  renderer_->Rasterise(request, &raster_);
  if (colour != RasterColour::kNone) {
    cv::Mat dst = colour_out->rowRange(row_begin, row_end);
    cv::remap(rgb ? raster_.rgb : raster_.grey, dst, map_fixed_.rowRange(row_begin, row_end),
              map_frac_.rowRange(row_begin, row_end), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar::all(0));
  }
  if (depth) RemapDepth(raster_.inverse_depth, map_x_, map_y_, row_begin, row_end, depth_out);
}

RenderedFrame CameraRenderer::Render(const SE3d& T_world_cam, Timestamp t_ns,
                                     const RenderOutputs& outputs) {
  return Render([&T_world_cam](Timestamp) { return T_world_cam; }, t_ns, outputs);
}

RenderedFrame CameraRenderer::Render(const CameraPoseFunction& T_world_cam_at, Timestamp t_ns,
                                     const RenderOutputs& outputs) {
  const int w = camera_->width();
  const int h = camera_->height();
  const RasterColour mode = outputs.colour ? RasterColour::kRgb
                            : outputs.grey ? RasterColour::kGrey
                                           : RasterColour::kNone;
  const bool want_colour = mode != RasterColour::kNone;
  const double gain = sensor_.gain();
  const int samples = options_.exposure_time_s > 0.0 ? options_.motion_blur_samples : 1;

  // Rolling-shutter bands and their time offsets from t_ns.
  struct Band {
    int row_begin, row_end;
    Timestamp offset_ns;
  };
  std::vector<Band> bands;
  const int num_bands =
      options_.line_delay_s > 0.0 ? std::min(options_.rolling_shutter_bands, h) : 1;
  for (int b = 0; b < num_bands; ++b) {
    const int r0 = b * h / num_bands;
    const int r1 = (b + 1) * h / num_bands;
    const double middle_row = 0.5 * (r0 + r1 - 1);
    bands.push_back({r0, r1, FromSeconds((middle_row - 0.5 * (h - 1)) * options_.line_delay_s)});
  }

  RenderedFrame frame;
  frame.t_ns = t_ns;
  frame.gain = gain;
  cv::Mat image;
  if (want_colour) image.create(h, w, mode == RasterColour::kRgb ? CV_8UC3 : CV_8UC1);
  if (outputs.depth) frame.depth.create(h, w, CV_32FC1);
  // An odd number of sub-frames has one at t_ns, which also gives the depth.
  const bool depth_in_middle = outputs.depth && samples % 2 == 1;
  cv::Mat sum;
  for (int i = 0; i < samples && (want_colour || depth_in_middle); ++i) {
    const Timestamp t_i =
        t_ns + FromSeconds(((i + 0.5) / samples - 0.5) * options_.exposure_time_s);
    const bool depth = depth_in_middle && i == samples / 2;
    for (const Band& band : bands) {
      RenderPass(T_world_cam_at(t_i + band.offset_ns), band.row_begin, band.row_end, mode, depth,
                 gain, &image, &frame.depth);
    }
    if (samples > 1 && want_colour) {
      if (sum.empty()) sum = cv::Mat::zeros(h, w, CV_MAKETYPE(CV_16U, image.channels()));
      cv::add(sum, image, sum, cv::noArray(), sum.type());
    }
  }
  if (outputs.depth && !depth_in_middle) {
    for (const Band& band : bands) {
      RenderPass(T_world_cam_at(t_ns + band.offset_ns), band.row_begin, band.row_end,
                 RasterColour::kNone, true, gain, nullptr, &frame.depth);
    }
  }
  if (!sum.empty()) sum.convertTo(image, image.type(), 1.0 / samples);
  if (!want_colour) return frame;

  // Sensor effects on the final image; grey from colour when both are asked for, so that they
  // agree (and share the noise).
  sensor_.Apply(t_ns, &image);
  if (outputs.colour) {
    cv::cvtColor(image, frame.colour, cv::COLOR_RGB2BGR);
    if (outputs.grey) cv::cvtColor(frame.colour, frame.grey, cv::COLOR_BGR2GRAY);
  } else {
    frame.grey = image;
  }
  sensor_.UpdateExposure(t_ns, image);
  return frame;
}

}  // namespace mavis::sim
