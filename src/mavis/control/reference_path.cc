#include "mavis/control/reference_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "mavis/base/errors.h"

namespace mavis::control {

void ReferencePathOptions::Check() const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  MAVIS_CHECK_OPTION_GT(speed_mps, 0.0);
  MAVIS_CHECK_OPTION_LT(speed_mps, kInf);
  MAVIS_CHECK_OPTION_GT(max_accel_mps2, 0.0);
  MAVIS_CHECK_OPTION_LT(max_accel_mps2, kInf);
  MAVIS_CHECK_OPTION_GE(corner_radius_m, 0.0);
  MAVIS_CHECK_OPTION_LT(corner_radius_m, kInf);
  MAVIS_CHECK_OPTION_GT(stop_turn_angle_rad, 0.0);
  MAVIS_CHECK_OPTION_LE(stop_turn_angle_rad, std::numbers::pi);
  MAVIS_CHECK_OPTION_GE(start_hold_s, 0.0);
  MAVIS_CHECK_OPTION_GE(end_hold_s, 0.0);
  MAVIS_CHECK_OPTION_LT(start_hold_s, kInf);
  MAVIS_CHECK_OPTION_LT(end_hold_s, kInf);
  if (!std::isfinite(yaw_rad)) throw InvalidOptions("invalid option: yaw_rad must be finite");
}

void ReferencePath::AddStretch(Stretch st) {
  st.length = 0.0;
  double min_radius = std::numeric_limits<double>::infinity();
  for (const Segment& s : st.segments) {
    st.length += s.length;
    if (s.arc) min_radius = std::min(min_radius, s.radius);
  }
  if (st.length <= 1e-12) return;
  const double a = options_.max_accel_mps2;
  double v = options_.speed_mps;
  if (std::isfinite(min_radius)) v = std::min(v, std::sqrt(a * min_radius));
  // A stretch too short to reach v is a triangle.
  v = std::min(v, std::sqrt(a * st.length));
  st.cruise_speed = v;
  st.accel = a;
  st.duration = 2.0 * v / a + (st.length - v * v / a) / v;
  st.t_start = options_.start_hold_s;
  if (!stretches_.empty()) st.t_start = stretches_.back().t_start + stretches_.back().duration;
  length_m_ += st.length;
  stretches_.push_back(std::move(st));
}

void ReferencePath::Finish(const Eigen::Vector3d& last_point) {
  last_point_ = last_point;
  const double moving = stretches_.empty() ? 0.0
                                           : stretches_.back().t_start +
                                                 stretches_.back().duration - options_.start_hold_s;
  duration_s_ = options_.start_hold_s + moving + options_.end_hold_s;
}

ReferencePath ReferencePath::FromWaypoints(const std::vector<Eigen::Vector3d>& waypoints,
                                           const ReferencePathOptions& options) {
  options.Check();
  if (waypoints.empty()) throw InvalidOptions("reference path: no waypoints");
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (!waypoints[i].allFinite()) {
      throw InvalidOptions(fmt::format("reference path: waypoint {} is not finite", i));
    }
    if (pts.empty() || (waypoints[i] - pts.back()).norm() > 1e-9) pts.push_back(waypoints[i]);
  }
  ReferencePath path;
  path.options_ = options;
  path.first_point_ = pts.front();
  const std::size_t n = pts.size();
  // Tangent length of the fillet at each point (0 at the ends and at stops).
  std::vector<double> tangent(n, 0.0), radius(n, 0.0), turn(n, 0.0);
  std::vector<bool> stop(n, false);
  stop[0] = stop[n - 1] = true;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector3d d1 = (pts[i] - pts[i - 1]).normalized();
    const Eigen::Vector3d d2 = (pts[i + 1] - pts[i]).normalized();
    turn[i] = std::acos(std::clamp(d1.dot(d2), -1.0, 1.0));
    if (turn[i] > options.stop_turn_angle_rad) {
      stop[i] = true;
    } else if (turn[i] > 1e-9 && options.corner_radius_m > 0.0) {
      const double half = std::tan(0.5 * turn[i]);
      const double max_tangent =
          0.5 * std::min((pts[i] - pts[i - 1]).norm(), (pts[i + 1] - pts[i]).norm());
      tangent[i] = std::min(options.corner_radius_m * half, max_tangent);
      radius[i] = tangent[i] / half;
    }
  }
  Stretch st;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Eigen::Vector3d d = (pts[i + 1] - pts[i]).normalized();
    Segment line;
    line.start = pts[i] + d * tangent[i];
    line.direction = d;
    line.length = (pts[i + 1] - pts[i]).norm() - tangent[i] - tangent[i + 1];
    if (line.length > 1e-12) st.segments.push_back(line);
    const std::size_t j = i + 1;
    if (stop[j]) {
      path.AddStretch(std::move(st));
      st = Stretch{};
    } else if (tangent[j] > 0.0) {
      const Eigen::Vector3d d2 = (pts[j + 1] - pts[j]).normalized();
      Segment arc;
      arc.arc = true;
      arc.start = pts[j] - d * tangent[j];
      arc.direction = d;
      arc.normal = (d2 - d.dot(d2) * d).normalized();
      arc.radius = radius[j];
      arc.center = arc.start + arc.radius * arc.normal;
      arc.length = arc.radius * turn[j];
      st.segments.push_back(arc);
    }
  }
  path.Finish(pts.back());
  return path;
}

ReferencePath ReferencePath::Circle(const Eigen::Vector3d& center, double radius_m, double laps,
                                    const ReferencePathOptions& options, double phase_rad) {
  options.Check();
  if (!center.allFinite() || !(radius_m > 0.0) || !std::isfinite(radius_m) || !(laps > 0.0) ||
      !std::isfinite(laps) || !std::isfinite(phase_rad)) {
    throw InvalidOptions(fmt::format(
        "circle path: centre finite, radius_m = {} and laps = {} must be > 0", radius_m, laps));
  }
  ReferencePath path;
  path.options_ = options;
  const Eigen::Vector3d radial(std::cos(phase_rad), std::sin(phase_rad), 0.0);
  Segment arc;
  arc.arc = true;
  arc.center = center;
  arc.radius = radius_m;
  arc.start = center + radius_m * radial;
  arc.normal = -radial;
  arc.direction = Eigen::Vector3d(-radial.y(), radial.x(), 0.0);
  arc.length = 2.0 * std::numbers::pi * radius_m * laps;
  path.first_point_ = arc.start;
  Stretch st;
  st.segments.push_back(arc);
  path.AddStretch(std::move(st));
  const double end_angle = arc.length / radius_m;
  path.Finish(center +
              radius_m * (-arc.normal * std::cos(end_angle) + arc.direction * std::sin(end_angle)));
  return path;
}

void ReferencePath::Evaluate(const Segment& seg, double s, double speed, double accel_along,
                             PathSample& out) {
  if (!seg.arc) {
    out.p_world = seg.start + seg.direction * s;
    out.v_world = seg.direction * speed;
    out.a_world = seg.direction * accel_along;
    return;
  }
  const double phi = s / seg.radius;
  const double c = std::cos(phi), sn = std::sin(phi);
  out.p_world = seg.center + seg.radius * (-seg.normal * c + seg.direction * sn);
  const Eigen::Vector3d tangent = seg.normal * sn + seg.direction * c;
  const Eigen::Vector3d inward = seg.normal * c - seg.direction * sn;
  out.v_world = tangent * speed;
  out.a_world = tangent * accel_along + inward * (speed * speed / seg.radius);
}

PathSample ReferencePath::Sample(double t_s) const {
  PathSample out;
  out.t_s = t_s;
  out.yaw_rad = options_.yaw_rad;
  out.p_world = first_point_;
  if (stretches_.empty() || !(t_s > stretches_.front().t_start)) return out;
  const auto it = std::upper_bound(stretches_.begin(), stretches_.end(), t_s,
                                   [](double t, const Stretch& s) { return t < s.t_start; });
  if (it == stretches_.begin()) return out;
  const Stretch& st = *std::prev(it);
  const double tau = t_s - st.t_start;
  if (tau >= st.duration) {
    // Between stretches only at a stop, or after the end: at rest on the stretch's end point.
    Evaluate(st.segments.back(), st.segments.back().length, 0.0, 0.0, out);
    out.v_world.setZero();
    out.a_world.setZero();
    return out;
  }
  const double v = st.cruise_speed, a = st.accel;
  const double t_acc = v / a;
  double s = 0.0, speed = 0.0, accel = 0.0;
  if (tau < t_acc) {
    s = 0.5 * a * tau * tau;
    speed = a * tau;
    accel = a;
  } else if (tau < st.duration - t_acc) {
    s = 0.5 * v * t_acc + v * (tau - t_acc);
    speed = v;
  } else {
    const double r = st.duration - tau;
    s = st.length - 0.5 * a * r * r;
    speed = a * r;
    accel = -a;
  }
  s = std::clamp(s, 0.0, st.length);
  for (const Segment& seg : st.segments) {
    if (s <= seg.length || &seg == &st.segments.back()) {
      Evaluate(seg, std::min(s, seg.length), speed, accel, out);
      return out;
    }
    s -= seg.length;
  }
  return out;
}

std::vector<PathSample> ReferencePath::SampleTicks(double rate_hz) const {
  MAVIS_CHECK(rate_hz > 0.0 && std::isfinite(rate_hz), "rate {} Hz", rate_hz);
  const auto n = static_cast<std::size_t>(std::floor(duration_s_ * rate_hz + 1e-9)) + 1;
  std::vector<PathSample> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(Sample(static_cast<double>(i) / rate_hz));
  return out;
}

ReferencePath HoverPath(const Eigen::Vector3d& p_world, double duration_s, double yaw_rad) {
  ReferencePathOptions o;
  o.yaw_rad = yaw_rad;
  o.start_hold_s = duration_s;
  return ReferencePath::FromWaypoints({p_world}, o);
}

ReferencePath SquarePath(const Eigen::Vector3d& c, double side_m, int laps,
                         const ReferencePathOptions& options) {
  if (!(side_m > 0.0) || laps < 1) {
    throw InvalidOptions(
        fmt::format("square path: side_m = {} must be > 0 and laps = {} >= 1", side_m, laps));
  }
  const double h = 0.5 * side_m;
  const std::vector<Eigen::Vector3d> corners = {
      c + Eigen::Vector3d(-h, -h, 0.0), c + Eigen::Vector3d(h, -h, 0.0),
      c + Eigen::Vector3d(h, h, 0.0), c + Eigen::Vector3d(-h, h, 0.0)};
  std::vector<Eigen::Vector3d> w;
  for (int lap = 0; lap < laps; ++lap) w.insert(w.end(), corners.begin(), corners.end());
  w.push_back(corners.front());
  return ReferencePath::FromWaypoints(w, options);
}

ReferencePath DiamondPath(const Eigen::Vector3d& c, double half_diagonal_m, int laps,
                          const ReferencePathOptions& options) {
  if (!(half_diagonal_m > 0.0) || laps < 1) {
    throw InvalidOptions(
        fmt::format("diamond path: half_diagonal_m = {} must be > 0 and laps = {} >= 1",
                    half_diagonal_m, laps));
  }
  const double h = half_diagonal_m;
  const std::vector<Eigen::Vector3d> corners = {
      c + Eigen::Vector3d(0.0, -h, 0.0), c + Eigen::Vector3d(h, 0.0, 0.0),
      c + Eigen::Vector3d(0.0, h, 0.0), c + Eigen::Vector3d(-h, 0.0, 0.0)};
  std::vector<Eigen::Vector3d> w;
  for (int lap = 0; lap < laps; ++lap) w.insert(w.end(), corners.begin(), corners.end());
  w.push_back(corners.front());
  return ReferencePath::FromWaypoints(w, options);
}

ReferencePath DiagonalPath(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int repeats,
                           const ReferencePathOptions& options) {
  if (repeats < 1) {
    throw InvalidOptions(fmt::format("diagonal path: repeats = {} must be >= 1", repeats));
  }
  std::vector<Eigen::Vector3d> w = {a};
  for (int i = 0; i < repeats; ++i) {
    w.push_back(b);
    w.push_back(a);
  }
  return ReferencePath::FromWaypoints(w, options);
}

}  // namespace mavis::control
