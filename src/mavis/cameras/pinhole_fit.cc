#include "mavis/cameras/pinhole_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis {

namespace {

constexpr int kBisectionSteps = 40;
constexpr int kInnerCheckSamplesPerEdge = 128;

// Half sizes and centre of a field on the z = 1 plane; blending these (rather than focal
// lengths) makes balance move the field edges linearly.
struct FieldShape {
  double half_x = 0.0;
  double half_y = 0.0;
  double centre_x = 0.0;
  double centre_y = 0.0;
};

bool RectInsideImage(const CameraModel& camera, const SO3d& R_cam_target,
                     const NormalisedRect& rect) {
  const double max_u = camera.width() - 1.0 + 1e-9;
  const double max_v = camera.height() - 1.0 + 1e-9;
  const auto inside = [&](double x, double y) {
    Eigen::Vector2d uv;
    return camera.Project(R_cam_target * Eigen::Vector3d(x, y, 1.0), &uv) && uv.x() >= -1e-9 &&
           uv.y() >= -1e-9 && uv.x() <= max_u && uv.y() <= max_v;
  };
  for (int i = 0; i <= kInnerCheckSamplesPerEdge; ++i) {
    const double a = static_cast<double>(i) / kInnerCheckSamplesPerEdge;
    const double x = rect.x_min + a * rect.width();
    const double y = rect.y_min + a * rect.height();
    if (!inside(x, rect.y_min) || !inside(x, rect.y_max) || !inside(rect.x_min, y) ||
        !inside(rect.x_max, y)) {
      return false;
    }
  }
  return true;
}

NormalisedRect Scaled(const NormalisedRect& r, double cx, double cy, double s) {
  return {cx + s * (r.x_min - cx), cx + s * (r.x_max - cx), cy + s * (r.y_min - cy),
          cy + s * (r.y_max - cy)};
}

FieldShape ShapeOf(const NormalisedRect& rect, bool inner, const PinholeFitOptions& options) {
  FieldShape s;
  if (options.centre_principal_point) {
    const auto pick = [inner](double a, double b) {
      return inner ? std::min(a, b) : std::max(a, b);
    };
    s.half_x = pick(-rect.x_min, rect.x_max);
    s.half_y = pick(-rect.y_min, rect.y_max);
  } else {
    s.half_x = 0.5 * rect.width();
    s.half_y = 0.5 * rect.height();
    s.centre_x = 0.5 * (rect.x_min + rect.x_max);
    s.centre_y = 0.5 * (rect.y_min + rect.y_max);
  }
  if (!(s.half_x > 0.0 && s.half_y > 0.0)) {
    throw InvalidOptions(
        fmt::format("cannot fit a pinhole camera: the {} field [{}, {}] x [{}, {}] is empty{}",
                    inner ? "all-valid" : "full", rect.x_min, rect.x_max, rect.y_min, rect.y_max,
                    options.centre_principal_point ? " or does not contain the optical axis" : ""));
  }
  if (options.same_focal) {
    // Focal lengths that would fit each axis; inner takes the larger (smaller field), outer
    // the smaller, so the field stays inside (or around) the rectangle on both axes.
    const double fx = (options.width - 1.0) / (2.0 * s.half_x);
    const double fy = (options.height - 1.0) / (2.0 * s.half_y);
    const double f = inner ? std::max(fx, fy) : std::min(fx, fy);
    s.half_x = (options.width - 1.0) / (2.0 * f);
    s.half_y = (options.height - 1.0) / (2.0 * f);
  }
  return s;
}

}  // namespace

void PinholeFitOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(width, 0);
  MAVIS_CHECK_OPTION_GE(height, 0);
  MAVIS_CHECK_OPTION_GE(balance, 0.0);
  MAVIS_CHECK_OPTION_LE(balance, 1.0);
  MAVIS_CHECK_OPTION_GT(fov_scale, 0.0);
  MAVIS_CHECK_OPTION_GT(max_field_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_LT(max_field_angle_deg, 90.0);
}

CameraField ComputeCameraField(const CameraModel& camera, const SO3d& R_target_cam,
                               double max_field_angle_deg) {
  MAVIS_CHECK_OPTION_GT(max_field_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_LT(max_field_angle_deg, 90.0);
  const double cos_max = std::cos(max_field_angle_deg * std::numbers::pi / 180.0);
  const auto ray_of = [&](const Eigen::Vector2d& uv, Eigen::Vector2d* xn_target) {
    Eigen::Vector3d p_cam;
    if (!camera.Unproject(uv, &p_cam)) return false;
    const Eigen::Vector3d p_target = R_target_cam * p_cam;
    if (!(p_target.z() > cos_max * p_target.norm())) return false;
    *xn_target = p_target.head<2>() / p_target.z();
    return true;
  };

  Eigen::Vector2d centre_uv;
  if (!camera.Project(Eigen::Vector3d::UnitZ(), &centre_uv)) {
    centre_uv << 0.5 * (camera.width() - 1.0), 0.5 * (camera.height() - 1.0);
  }
  Eigen::Vector2d centre_xn;
  if (!ray_of(centre_uv, &centre_xn)) {
    throw InvalidOptions(
        fmt::format("{} camera: its optical axis is more than {} deg from the target axis",
                    camera.model_name(), max_field_angle_deg));
  }
  // A border pixel without a usable ray is replaced by the last usable point on the segment
  // from the image centre to it: the border of the valid field.
  const auto border_ray = [&](const Eigen::Vector2d& uv) {
    Eigen::Vector2d xn;
    if (ray_of(uv, &xn)) return xn;
    double lo = 0.0;
    double hi = 1.0;
    Eigen::Vector2d best = centre_xn;
    for (int i = 0; i < kBisectionSteps; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (ray_of(centre_uv + mid * (uv - centre_uv), &xn)) {
        lo = mid;
        best = xn;
      } else {
        hi = mid;
      }
    }
    return best;
  };

  const int w = camera.width();
  const int h = camera.height();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  CameraField field;
  field.outer = {kInf, -kInf, kInf, -kInf};
  NormalisedRect inner{-kInf, kInf, -kInf, kInf};
  const auto add_outer = [&](const Eigen::Vector2d& xn) {
    field.outer.x_min = std::min(field.outer.x_min, xn.x());
    field.outer.x_max = std::max(field.outer.x_max, xn.x());
    field.outer.y_min = std::min(field.outer.y_min, xn.y());
    field.outer.y_max = std::max(field.outer.y_max, xn.y());
  };
  for (int v = 0; v < h; ++v) {
    const Eigen::Vector2d left = border_ray({0.0, v});
    const Eigen::Vector2d right = border_ray({w - 1.0, v});
    inner.x_min = std::max(inner.x_min, left.x());
    inner.x_max = std::min(inner.x_max, right.x());
    add_outer(left);
    add_outer(right);
  }
  for (int u = 0; u < w; ++u) {
    const Eigen::Vector2d top = border_ray({u, 0.0});
    const Eigen::Vector2d bottom = border_ray({u, h - 1.0});
    inner.y_min = std::max(inner.y_min, top.y());
    inner.y_max = std::min(inner.y_max, bottom.y());
    add_outer(top);
    add_outer(bottom);
  }
  if (field.outer.empty()) {
    throw InvalidOptions(fmt::format("{} camera: no pixel on the image border has a valid ray",
                                     camera.model_name()));
  }

  // The border-based rectangle is exact for fields bounded by the four image edges; rotations
  // and fields cut by the model's valid region can bulge into it, so shrink it until its
  // border projects inside the image.
  double cx = 0.5 * (inner.x_min + inner.x_max);
  double cy = 0.5 * (inner.y_min + inner.y_max);
  const SO3d R_cam_target = R_target_cam.inverse();
  if (inner.empty() || !RectInsideImage(camera, R_cam_target, Scaled(inner, cx, cy, 0.0))) {
    cx = centre_xn.x();
    cy = centre_xn.y();
    inner = field.outer;
  }
  if (!RectInsideImage(camera, R_cam_target, inner)) {
    double lo = 0.0;
    double hi = 1.0;
    for (int i = 0; i < kBisectionSteps; ++i) {
      const double mid = 0.5 * (lo + hi);
      (RectInsideImage(camera, R_cam_target, Scaled(inner, cx, cy, mid)) ? lo : hi) = mid;
    }
    inner = Scaled(inner, cx, cy, lo);
  }
  field.inner = inner;
  return field;
}

CameraField CombineFields(const CameraField& a, const CameraField& b) {
  CameraField c;
  c.inner = {std::max(a.inner.x_min, b.inner.x_min), std::min(a.inner.x_max, b.inner.x_max),
             std::max(a.inner.y_min, b.inner.y_min), std::min(a.inner.y_max, b.inner.y_max)};
  c.outer = {std::min(a.outer.x_min, b.outer.x_min), std::max(a.outer.x_max, b.outer.x_max),
             std::min(a.outer.y_min, b.outer.y_min), std::max(a.outer.y_max, b.outer.y_max)};
  return c;
}

PinholeCamera FitPinholeToField(const CameraField& field, const PinholeFitOptions& options) {
  options.Check();
  MAVIS_CHECK_OPTION_GT(options.width, 1);
  MAVIS_CHECK_OPTION_GT(options.height, 1);
  const FieldShape in = ShapeOf(field.inner, /*inner=*/true, options);
  const FieldShape out = ShapeOf(field.outer, /*inner=*/false, options);
  const double b = options.balance;
  const auto mix = [b](double x, double y) { return (1.0 - b) * x + b * y; };
  const double half_x = mix(in.half_x, out.half_x) * options.fov_scale;
  const double half_y = mix(in.half_y, out.half_y) * options.fov_scale;
  const double fu = (options.width - 1.0) / (2.0 * half_x);
  // Computed once so that same_focal gives fu == fv exactly, not up to rounding.
  const double fv = options.same_focal ? fu : (options.height - 1.0) / (2.0 * half_y);
  const double cu = 0.5 * (options.width - 1.0) - fu * mix(in.centre_x, out.centre_x);
  const double cv = 0.5 * (options.height - 1.0) - fv * mix(in.centre_y, out.centre_y);
  return PinholeCamera(Eigen::Vector4d(fu, fv, cu, cv), options.width, options.height);
}

PinholeCamera FitPinholeCamera(const CameraModel& camera, const PinholeFitOptions& options,
                               const SO3d& R_target_cam) {
  options.Check();
  PinholeFitOptions sized = options;
  if (sized.width == 0) sized.width = camera.width();
  if (sized.height == 0) sized.height = camera.height();
  return FitPinholeToField(ComputeCameraField(camera, R_target_cam, options.max_field_angle_deg),
                           sized);
}

}  // namespace mavis
