#include "mavis/nbv/baseline_plans.h"

#include <cmath>

#include "mavis/base/errors.h"
#include "mavis/nbv/camera_view.h"

namespace mavis::nbv {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;

struct Names {
  BaselinePlanKind kind;
  const char* name;
};
constexpr Names kNames[] = {{BaselinePlanKind::kGridDownward, "grid_downward"},
                            {BaselinePlanKind::kGridMultiAngle, "grid_multi_angle"},
                            {BaselinePlanKind::kRectangleDense, "rectangle_dense"},
                            {BaselinePlanKind::kRectangleSparse, "rectangle_sparse"},
                            {BaselinePlanKind::kTwoCircles, "two_circles"}};

SE3d Looking(const Eigen::Vector3d& position, const Eigen::Vector3d& forward,
             const Eigen::Vector3d& right_hint = Eigen::Vector3d::UnitY()) {
  return SE3d(LookAtRotation(forward, right_hint), position);
}

std::vector<Eigen::Vector3d> GridPositions(const BaselinePlanOptions& o) {
  const Eigen::Vector2d lo = o.box_min.head<2>() - Eigen::Vector2d::Constant(o.grid_margin_m);
  const Eigen::Vector2d hi = o.box_max.head<2>() + Eigen::Vector2d::Constant(o.grid_margin_m);
  const double z = o.box_max.z() + o.grid_height_above_m;
  std::vector<Eigen::Vector3d> positions;
  for (int j = 0; j < o.grid_ny; ++j) {
    for (int k = 0; k < o.grid_nx; ++k) {
      const int i = j % 2 == 0 ? k : o.grid_nx - 1 - k;  // serpentine
      const double x = o.grid_nx == 1 ? 0.5 * (lo.x() + hi.x())
                                      : lo.x() + (hi.x() - lo.x()) * i / (o.grid_nx - 1);
      const double y = o.grid_ny == 1 ? 0.5 * (lo.y() + hi.y())
                                      : lo.y() + (hi.y() - lo.y()) * j / (o.grid_ny - 1);
      positions.emplace_back(x, y, z);
    }
  }
  return positions;
}

// `count` views evenly spaced by arc length along the rectangle, at height z.
void AppendRectangleRing(const BaselinePlanOptions& o, int count, double z,
                         std::vector<SE3d>* views) {
  const Eigen::Vector2d lo =
      o.box_min.head<2>() - Eigen::Vector2d::Constant(o.rectangle_distance_m);
  const Eigen::Vector2d hi =
      o.box_max.head<2>() + Eigen::Vector2d::Constant(o.rectangle_distance_m);
  const double w = hi.x() - lo.x();
  const double h = hi.y() - lo.y();
  const double perimeter = 2.0 * (w + h);
  const double target_z = 0.5 * (o.box_min.z() + o.box_max.z());
  for (int i = 0; i < count; ++i) {
    double s = perimeter * (i + 0.5) / count;
    Eigen::Vector2d p;
    Eigen::Vector2d inward;
    if (s < w) {
      p = Eigen::Vector2d(lo.x() + s, lo.y());
      inward = Eigen::Vector2d::UnitY();
    } else if ((s -= w) < h) {
      p = Eigen::Vector2d(hi.x(), lo.y() + s);
      inward = -Eigen::Vector2d::UnitX();
    } else if ((s -= h) < w) {
      p = Eigen::Vector2d(hi.x() - s, hi.y());
      inward = -Eigen::Vector2d::UnitY();
    } else {
      s -= w;
      p = Eigen::Vector2d(lo.x(), hi.y() - s);
      inward = Eigen::Vector2d::UnitX();
    }
    // Pitched toward the box's mid-height at the face it looks across.
    const double pitch = std::atan2(z - target_z, o.rectangle_distance_m);
    const Eigen::Vector3d forward(std::cos(pitch) * inward.x(), std::cos(pitch) * inward.y(),
                                  -std::sin(pitch));
    views->push_back(Looking(Eigen::Vector3d(p.x(), p.y(), z), forward));
  }
}

}  // namespace

const char* BaselinePlanName(BaselinePlanKind kind) {
  for (const Names& n : kNames) {
    if (n.kind == kind) return n.name;
  }
  return "?";
}

BaselinePlanKind ParseBaselinePlanKind(const std::string& name) {
  std::string known;
  for (const Names& n : kNames) {
    if (name == n.name) return n.kind;
    known += known.empty() ? n.name : std::string(", ") + n.name;
  }
  throw InvalidOptions("invalid option: baseline plan '" + name + "'; known: " + known);
}

std::vector<BaselinePlanKind> AllBaselinePlanKinds() {
  std::vector<BaselinePlanKind> kinds;
  for (const Names& n : kNames) kinds.push_back(n.kind);
  return kinds;
}

void BaselinePlanOptions::Check() const {
  if ((box_max.array() <= box_min.array()).any()) {
    throw InvalidOptions("invalid option: box_max must be above box_min on every axis");
  }
  MAVIS_CHECK_OPTION_GE(grid_nx, 1);
  MAVIS_CHECK_OPTION_GE(grid_ny, 1);
  MAVIS_CHECK_OPTION_GE(grid_margin_m, 0.0);
  MAVIS_CHECK_OPTION_GT(grid_height_above_m, 0.0);
  MAVIS_CHECK_OPTION_GT(oblique_pitch_deg, 0.0);
  MAVIS_CHECK_OPTION_LT(oblique_pitch_deg, 90.0);
  MAVIS_CHECK_OPTION_GT(rectangle_distance_m, 0.0);
  MAVIS_CHECK_OPTION_GE(rectangle_dense_views, 1);
  MAVIS_CHECK_OPTION_GE(rectangle_sparse_views, 1);
  MAVIS_CHECK_OPTION_GT(circle_radius_m, 0.0);
  if (rectangle_heights_m.empty())
    throw InvalidOptions("invalid option: rectangle_heights_m is empty");
  if (circle_heights_m.empty() || circle_heights_m.size() != circle_views.size()) {
    throw InvalidOptions(
        "invalid option: circle_heights_m and circle_views must be non-empty and "
        "of the same length");
  }
  for (const int n : circle_views) {
    if (n < 1) throw InvalidOptions("invalid option: circle_views must all be >= 1");
  }
}

BaselinePlan MakeBaselinePlan(BaselinePlanKind kind, const BaselinePlanOptions& options) {
  options.Check();
  BaselinePlan plan;
  plan.kind = kind;
  std::vector<SE3d>& views = plan.T_world_cams;
  switch (kind) {
    case BaselinePlanKind::kGridDownward:
      for (const Eigen::Vector3d& p : GridPositions(options)) {
        views.push_back(Looking(p, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()));
      }
      break;
    case BaselinePlanKind::kGridMultiAngle: {
      const double pitch = options.oblique_pitch_deg * kRadPerDeg;
      for (const Eigen::Vector3d& p : GridPositions(options)) {
        views.push_back(Looking(p, -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()));
        for (int k = 0; k < 5; ++k) {
          const double yaw = 2.0 * kPi * k / 5.0;
          views.push_back(
              Looking(p, Eigen::Vector3d(std::cos(pitch) * std::cos(yaw),
                                         std::cos(pitch) * std::sin(yaw), -std::sin(pitch))));
        }
      }
      break;
    }
    case BaselinePlanKind::kRectangleDense:
    case BaselinePlanKind::kRectangleSparse: {
      const int total = kind == BaselinePlanKind::kRectangleDense ? options.rectangle_dense_views
                                                                  : options.rectangle_sparse_views;
      const int rings = static_cast<int>(options.rectangle_heights_m.size());
      for (int r = 0; r < rings; ++r) {
        const int count = total / rings + (r < total % rings ? 1 : 0);
        AppendRectangleRing(options, count, options.rectangle_heights_m[r], &views);
      }
      break;
    }
    case BaselinePlanKind::kTwoCircles: {
      const Eigen::Vector3d center = 0.5 * (options.box_min + options.box_max);
      for (std::size_t c = 0; c < options.circle_heights_m.size(); ++c) {
        const int n = options.circle_views[c];
        for (int i = 0; i < n; ++i) {
          const double a = 2.0 * kPi * i / n;
          const Eigen::Vector3d p(center.x() + options.circle_radius_m * std::cos(a),
                                  center.y() + options.circle_radius_m * std::sin(a),
                                  options.circle_heights_m[c]);
          views.push_back(LookAt(p, center));
        }
      }
      break;
    }
  }
  for (std::size_t i = 1; i < views.size(); ++i) {
    plan.path_length_m += (views[i].translation() - views[i - 1].translation()).norm();
  }
  return plan;
}

}  // namespace mavis::nbv
